// The report's document rendered as Markdown and as standalone HTML.
#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <map>
#include <set>

#include "eval/pose_hits.hpp"
#include "pipeline/io/yaml_util.hpp"
#include "pipeline/registration/method.hpp"
#include "reports/compare.hpp"
#include "reports/plot.hpp"
#include "reports/pose_summary.hpp"
#include "reports/report_writer.hpp"

namespace tb::reports::report_detail {

std::string md_cell(std::string s) {
  std::string o;
  for (const char c : s) o += c == '|' ? std::string("\\|") : std::string(1, c);
  return o;
}

std::string render_markdown(const std::vector<Block>& doc) {
  std::string o;
  for (const auto& b : doc) {
    switch (b.kind) {
      case Block::Heading:
        o += std::string(static_cast<std::size_t>(b.level), '#') + " " + b.text + "\n\n";
        break;
      case Block::Text:
        o += b.text + "\n\n";
        break;
      case Block::Image:
        o += "![" + b.text + "](" + b.table.header.at(0) + ")\n\n";
        break;
      case Block::Table: {
        if (!b.text.empty()) o += b.text + "\n\n";
        o += "|";
        for (const auto& h : b.table.header) o += " " + md_cell(h) + " |";
        o += "\n|";
        for (std::size_t i = 0; i < b.table.header.size(); ++i) o += i < 1 ? " --- |" : " ---: |";
        o += "\n";
        for (const auto& r : b.table.rows) {
          o += "|";
          for (const auto& c : r) o += " " + md_cell(c) + " |";
          o += "\n";
        }
        o += "\n";
        break;
      }
    }
  }
  return o;
}

// Markdown's `code` and **bold** in our text blocks, as HTML.
std::string html_inline(const std::string& s) {
  std::string o, e = xml_escape(s);
  bool code = false, bold = false;
  for (std::size_t i = 0; i < e.size(); ++i) {
    if (e[i] == '`') {
      o += code ? "</code>" : "<code>";
      code = !code;
    } else if (!code && e.compare(i, 2, "**") == 0) {
      o += bold ? "</b>" : "<b>";
      bold = !bold;
      ++i;
    } else {
      o += e[i];
    }
  }
  return o;
}

std::string render_html(const std::vector<Block>& doc, const std::string& title) {
  std::string o =
      "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>" + xml_escape(title) +
      "</title>\n<style>body{font-family:sans-serif;max-width:1100px;margin:2em auto;}"
      "table{border-collapse:collapse;margin:0 0 1.5em;}td,th{border:1px solid #bbb;padding:2px "
      "8px;text-align:right;}td:first-child,th:first-child{text-align:left;}"
      "tr.failed td{background:#fde0e0;}img{max-width:100%;}</style></head><body>\n";
  for (const auto& b : doc) {
    switch (b.kind) {
      case Block::Heading:
        o += fmt::format("<h{0}>{1}</h{0}>\n", b.level, html_inline(b.text));
        break;
      case Block::Text: {
        std::string t = b.text;
        if (t.rfind("- ", 0) == 0) {  // a list
          o += "<ul>";
          std::size_t start = 0;
          while (start < t.size()) {
            auto end = t.find('\n', start);
            if (end == std::string::npos) end = t.size();
            o += "<li>" + html_inline(t.substr(start + 2, end - start - 2)) + "</li>";
            start = end + 1;
          }
          o += "</ul>\n";
        } else {
          o += "<p>" + html_inline(t) + "</p>\n";
        }
        break;
      }
      case Block::Image:
        o += "<p><img src=\"" + xml_escape(b.table.header.at(0)) + "\" alt=\"" +
             xml_escape(b.text) + "\"></p>\n";
        break;
      case Block::Table: {
        if (!b.text.empty()) o += "<p>" + html_inline(b.text) + "</p>\n";
        o += "<table><tr>";
        for (const auto& h : b.table.header) o += "<th>" + xml_escape(h) + "</th>";
        o += "</tr>\n";
        for (const auto& r : b.table.rows) {
          const bool failed = std::find(r.begin(), r.end(), "FAILED") != r.end();
          o += failed ? "<tr class=\"failed\">" : "<tr>";
          for (const auto& c : r) o += "<td>" + xml_escape(c) + "</td>";
          o += "</tr>\n";
        }
        o += "</table>\n";
        break;
      }
    }
  }
  return o + "</body></html>\n";
}

}  // namespace tb::reports::report_detail
