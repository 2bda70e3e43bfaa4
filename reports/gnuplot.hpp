#pragma once

// Figures drawn by gnuplot (Debian's gnuplot-nox, installed by scripts/install-deps.sh): well
// kept, scriptable, and its cairo terminals write PNG (for the HTML report), SVG and PDF (for
// papers) from one script. Each figure's script, with its data inline, is kept beside the images
// (<stem>.gp) so a user can restyle it and re-run `gnuplot`.

#include <filesystem>
#include <string>

namespace tb::reports {

// Whether `gnuplot` can be run (found on PATH).
bool gnuplot_available();

// Writes <stem>.gp (`script`: everything but the terminal and output) and renders <stem>.png,
// <stem>.svg and <stem>.pdf at the given size. Throws std::runtime_error naming the script and
// quoting gnuplot's message when gnuplot fails.
void render_gnuplot(const std::filesystem::path& stem, const std::string& script, int width_px,
                    int height_px);

// Text for a double-quoted gnuplot string: backslashes and quotes escaped.
std::string gnuplot_quote(const std::string& text);

}  // namespace tb::reports
