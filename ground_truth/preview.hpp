#pragma once

#include <filesystem>
#include <vector>

namespace tb::gt {

// Writes contact sheets of a patient folder (any dataset v1 patient): depth (colour-mapped,
// invalid in black), color (the nearest color frame in time) and labels when present, for
// `tiles` frames spread over the sequence. Returns the files written (<patient>/preview/*.png).
std::vector<std::filesystem::path> write_contact_sheets(const std::filesystem::path& patient_dir,
                                                        int tiles = 12);

}  // namespace tb::gt
