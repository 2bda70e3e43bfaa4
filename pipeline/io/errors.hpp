#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace tb::io {

// The one exception type of the I/O boundary: a file and what is wrong with it.
// what() is "<file>: <problem>", ready to print as one line.
class DatasetError : public std::runtime_error {
 public:
  DatasetError(const std::filesystem::path& file, const std::string& problem);

  const std::filesystem::path& file() const { return file_; }
  const std::string& problem() const { return problem_; }

 private:
  std::filesystem::path file_;
  std::string problem_;
};

// A problem found while validating; inspection collects these instead of stopping at the first.
struct Problem {
  std::filesystem::path file;
  std::string message;

  std::string to_string() const;
};

inline Problem to_problem(const DatasetError& e) { return {e.file(), e.problem()}; }

}  // namespace tb::io
