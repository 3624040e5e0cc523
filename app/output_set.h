// A set of output files committed together: every content is first written to a temporary
// beside its target, and only when all are written are they renamed into place. A failure
// leaves no partial output and no temporary behind.
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace spherecal {

class OutputSet {
 public:
  void Add(const std::filesystem::path& path, std::string content);
  // Writes and renames everything; throws InputError naming the file that failed.
  void Commit();

 private:
  std::vector<std::pair<std::filesystem::path, std::string>> files_;
};

}  // namespace spherecal
