#include "pipeline/io/errors.hpp"

namespace tb::io {

DatasetError::DatasetError(const std::filesystem::path& file, const std::string& problem)
    : std::runtime_error(file.string() + ": " + problem), file_(file), problem_(problem) {}

std::string Problem::to_string() const { return file.string() + ": " + message; }

}  // namespace tb::io
