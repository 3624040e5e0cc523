// Checks of OpenCV FileStorage text (YAML, XML, JSON) made before OpenCV parses it, and of a
// matrix node before cv::read reads it: they refuse, with the file and line, what OpenCV's parser
// would read silently wrong, or crash, loop forever or exhaust memory on (OpenCV 4.6). Internal
// to the profile readers (import_profiles.cc); the .cc says for each check which defect it avoids.
#pragma once

#include <cstddef>
#include <string>

namespace cv {
class FileNode;
}

namespace spherecal::filestorage_guards {

// The 1-based line where YAML or XML nesting first exceeds `limit` levels, or 0: OpenCV's parsers
// recurse once per level (a stack overflow). May over-count, never under-counts.
int FileStorageNestingExceeded(const std::string& text, bool xml, int limit);

// The same for JSON: brackets outside strings and outside the comments OpenCV's reader skips.
int JsonNestingExceeded(const std::string& text, int limit);

// An upper bound of the values in the text, to refuse a huge profile before OpenCV's nodes (several
// times the text's size) fill memory.
size_t CountFileStorageValues(const std::string& text);

// Refuses a key given twice in one YAML block mapping or XML element: OpenCV keeps one silently.
void CheckFileStorageKeys(const std::string& text, bool xml, const std::string& file);

// Refuses a matrix node whose rows, cols, dt and data disagree (or exceed 3 x max_points values):
// cv::read allocates rows x cols first and could allocate gigabytes or overrun a fixed array.
void CheckMatrixHeader(const cv::FileNode& node, std::size_t max_points, const std::string& where);

// Refuses YAML document layouts that make OpenCV's YAML parser loop forever or over-read its
// buffer: one document, its first key in column 1, no empty key, nothing after its end.
void CheckYamlDocumentStarts(const std::string& text, const std::string& file);

// Refuses a CR that does not end its line: OpenCV reads nothing after it, the checks here would.
void CheckLineEnds(const std::string& text, const std::string& file);

// Refuses base64-encoded nodes of JSON and YAML: OpenCV's base64 reader can spin forever.
void CheckNoBase64(const std::string& text, bool json, const std::string& file);

// Refuses an XML attribute whose quoted value does not start on its '=' line (OpenCV dereferences
// a null pointer at the text's end) and type_id="binary" (base64).
void CheckXmlAttributeValues(const std::string& text, const std::string& file);

}  // namespace spherecal::filestorage_guards
