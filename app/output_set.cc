#include "app/output_set.h"

#include <unistd.h>

#include <fstream>

#include "core/error.h"

namespace spherecal {
namespace fs = std::filesystem;

void OutputSet::Add(const fs::path& path, std::string content) {
  files_.emplace_back(path, std::move(content));
}

void OutputSet::Commit() {
  std::vector<fs::path> temps;
  auto cleanup = [&]() {
    std::error_code ec;
    for (const auto& t : temps) fs::remove(t, ec);
  };
  for (const auto& [path, content] : files_) {
    const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) {
      cleanup();
      throw InputError(path.string() + ": folder '" + dir.string() + "' does not exist");
    }
    const fs::path tmp =
        dir / ("." + path.filename().string() + ".tmp-" + std::to_string(getpid()));
    temps.push_back(tmp);
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
    out.close();
    if (!out) {
      cleanup();
      throw InputError(path.string() + ": cannot write (not writable or disk full)");
    }
  }
  for (size_t i = 0; i < files_.size(); ++i) {
    std::error_code ec;
    fs::rename(temps[i], files_[i].first, ec);
    if (ec) {
      cleanup();
      throw InputError(files_[i].first.string() + ": cannot rename into place: " + ec.message());
    }
  }
  files_.clear();
}

}  // namespace spherecal
