#pragma once

// Checked access to YAML documents: every failure is a DatasetError naming the file and key.
// Internal to pipeline/io and to the configuration readers; not a public data format.

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "pipeline/io/errors.hpp"

namespace tb::io {

// Configuration files are small: anything larger than this is refused before it is read.
inline constexpr std::uintmax_t kMaxYamlBytes = 16u << 20;
inline constexpr int kMaxYamlDepth = 64;
inline constexpr std::size_t kMaxYamlNodes = 1u << 20;

// Parses a YAML file; a missing file, an unreadable one, a syntax error, a file over
// kMaxYamlBytes, nesting deeper than kMaxYamlDepth, more than kMaxYamlNodes values, a key that is
// not a plain value and a duplicate key are each a DatasetError.
YAML::Node load_yaml_file(const std::filesystem::path& file);

// A required map entry; `key` may be dotted ("depth.fx") only for the message.
YAML::Node require_key(const YAML::Node& map, const std::string& key,
                       const std::filesystem::path& file, const std::string& context = "");

double as_finite_double(const YAML::Node& node, const std::string& key,
                        const std::filesystem::path& file);
int as_int(const YAML::Node& node, const std::string& key, const std::filesystem::path& file);
std::string as_string(const YAML::Node& node, const std::string& key,
                      const std::filesystem::path& file);
// A frame id: a string of digits (leading zeros allowed), compared as an integer.
std::int64_t as_frame_id(const YAML::Node& node, const std::string& key,
                         const std::filesystem::path& file);
std::vector<double> as_double_list(const YAML::Node& node, const std::string& key,
                                   const std::filesystem::path& file, std::size_t expected_size);

// Rejects keys that are not in `allowed`, so that a typo is an error instead of being ignored.
void reject_unknown_keys(const YAML::Node& map, const std::vector<std::string>& allowed,
                         const std::filesystem::path& file, const std::string& context = "");

// The reason of the last failed system call (strerror(errno)), or "I/O error" when none is set.
std::string errno_text();

// Writes text atomically enough for our use (write to file, fail loudly, with the system's
// reason: "write failed: No space left on device").
void write_text_file(const std::filesystem::path& file, const std::string& text);
// The whole file as bytes; a file that cannot be opened is a DatasetError naming it.
std::string read_text_file(const std::filesystem::path& file);

// A double-quoted YAML scalar (backslash, quote and newline escaped), so that ids like 007 and
// texts with ': ' stay text.
std::string yaml_quoted(const std::string& s);

// Parses a whole string as a number (no trailing characters); false when it is not one.
bool parse_number(const std::string& text, double& value);

// Parses a frame id string: digits only, at most 18 of them.
bool parse_frame_id(const std::string& text, std::int64_t& value);

}  // namespace tb::io

namespace tb::io {
// The shortest decimal text that reads back to exactly `v` (std::to_chars).
std::string shortest(double v);
std::string shortest(float v);
}  // namespace tb::io
