// Pairing poses with profiles: natural order, numbers in names, sample ids.
#include <cctype>
#include <map>

#include "core/error.h"
#include "core/import.h"

namespace spherecal {
namespace fs = std::filesystem;

namespace {

bool IsDigit(char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; }

std::string FileName(const fs::path& p) { return p.filename().string(); }

}  // namespace

bool NaturalLess(const std::string& a, const std::string& b) {
  size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (IsDigit(a[i]) && IsDigit(b[j])) {
      size_t ie = i, je = j;
      while (ie < a.size() && IsDigit(a[ie])) ++ie;
      while (je < b.size() && IsDigit(b[je])) ++je;
      size_t is = i, js = j;  // Skip leading zeros.
      while (is + 1 < ie && a[is] == '0') ++is;
      while (js + 1 < je && b[js] == '0') ++js;
      if (ie - is != je - js) return ie - is < je - js;
      const int c = a.compare(is, ie - is, b, js, je - js);
      if (c != 0) return c < 0;
      i = ie;
      j = je;
      continue;
    }
    const char ca = static_cast<char>(std::tolower(static_cast<unsigned char>(a[i])));
    const char cb = static_cast<char>(std::tolower(static_cast<unsigned char>(b[j])));
    if (ca != cb) return ca < cb;
    ++i;
    ++j;
  }
  if ((i < a.size()) != (j < b.size())) return j < b.size();
  return a < b;  // Equal up to case and leading zeros: a fixed order anyway.
}

std::optional<int> LastNumber(const std::string& text) {
  size_t end = text.size();
  while (end > 0 && !IsDigit(text[end - 1])) --end;
  if (end == 0) return std::nullopt;
  size_t begin = end;
  while (begin > 0 && IsDigit(text[begin - 1])) --begin;
  while (begin + 1 < end && text[begin] == '0') ++begin;
  if (end - begin > 9) return std::nullopt;
  return std::stoi(text.substr(begin, end - begin));
}

std::string SampleIdFromName(const std::string& name) {
  std::string id;
  for (char c : name) {
    if (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.') id += c;
  }
  const size_t start = id.find_first_not_of(".-");
  return start == std::string::npos ? std::string() : id.substr(start);
}

Pairing PairPosesWithProfiles(const std::vector<ImportedPose>& poses, const std::string& pose_file,
                              const std::vector<fs::path>& profiles, PairBy by) {
  Pairing pairing;
  if (by == PairBy::kOrder) {
    if (poses.size() != profiles.size()) {
      throw InputError(pose_file + ": " + std::to_string(poses.size()) + " poses but " +
                       std::to_string(profiles.size()) + " profile files" +
                       (profiles.size() < 2 ? std::string()
                                            : " (" + FileName(profiles.front()) + " .. " +
                                                  FileName(profiles.back()) + ")") +
                       "; pairing by order needs one profile per pose");
    }
    int differing = 0;
    std::string first;
    for (size_t i = 0; i < poses.size(); ++i) {
      pairing.pairs.emplace_back(i, i);
      const std::optional<int> n = LastNumber(profiles[i].stem().string());
      if (poses[i].number && n && *poses[i].number != *n && differing++ == 0) {
        first = poses[i].name + " with " + FileName(profiles[i]);
      }
    }
    if (differing > 0) {
      pairing.warnings.push_back("pairing by order puts " + first + " (" +
                                 std::to_string(differing) +
                                 " pairs' numbers differ); pair by name if the numbers match");
    }
    return pairing;
  }
  std::map<int, size_t> profile_of;
  for (size_t k = 0; k < profiles.size(); ++k) {
    const std::optional<int> n = LastNumber(profiles[k].stem().string());
    if (!n) throw InputError(profiles[k].string() + ": no number in the file name to pair by");
    auto [it, added] = profile_of.emplace(*n, k);
    if (!added) {
      throw InputError(profiles[k].string() + ": number " + std::to_string(*n) +
                       " is also the number of " + profiles[it->second].string());
    }
  }
  std::map<int, size_t> pose_of;
  for (size_t i = 0; i < poses.size(); ++i) {
    const std::string where =
        (poses[i].file.empty() ? pose_file : poses[i].file) + ":" + std::to_string(poses[i].line);
    if (!poses[i].number)
      throw InputError(where + ": " + poses[i].name + " has no number to pair by");
    auto [it, added] = pose_of.emplace(*poses[i].number, i);
    if (!added) {
      throw InputError(where + ": " + poses[i].name + " has the number " +
                       std::to_string(*poses[i].number) + " of " + poses[it->second].name);
    }
  }
  for (const auto& [n, k] : profile_of) {
    if (!pose_of.count(n)) {
      throw InputError(profiles[k].string() + ": no pose numbered " + std::to_string(n) + " in " +
                       pose_file);
    }
  }
  for (size_t i = 0; i < poses.size(); ++i) {
    auto it = profile_of.find(*poses[i].number);
    if (it == profile_of.end()) {
      pairing.unpaired_poses.push_back(i);
    } else {
      pairing.pairs.emplace_back(i, it->second);
    }
  }
  return pairing;
}

}  // namespace spherecal
