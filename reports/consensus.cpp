#include "reports/consensus.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

namespace tb::reports {
namespace {

constexpr const char* kDisagree = "methods disagree";
constexpr const char* kNoConsensus = "no consensus";

double rotation_distance_deg(const Eigen::Matrix4d& a, const Eigen::Matrix4d& b) {
  const Eigen::Matrix3d d = a.topLeftCorner<3, 3>().transpose() * b.topLeftCorner<3, 3>();
  return Eigen::AngleAxisd(d).angle() * 180.0 / M_PI;
}

// The row's own reasons: the consensus' removed, so that applying it again adds them once.
std::vector<std::string> own_reasons(const std::string& text) {
  std::vector<std::string> out;
  for (std::string& r : split_reasons(text))
    if (r.find(kDisagree) == std::string::npos && r.find(kNoConsensus) == std::string::npos)
      out.push_back(std::move(r));
  return out;
}

}  // namespace

std::vector<std::string> split_reasons(const std::string& text) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find("; ", start);
    if (end == std::string::npos) end = text.size();
    if (end > start) out.push_back(text.substr(start, end - start));
    start = end + 2;
  }
  return out;
}

std::string format_estimate(const Eigen::Matrix4d& T) {
  const Eigen::Quaterniond q(Eigen::Matrix3d(T.topLeftCorner<3, 3>()));
  return fmt::format("{:.9g} {:.9g} {:.9g} {:.9g} {:.6f} {:.6f} {:.6f}", q.w(), q.x(), q.y(), q.z(),
                     T(0, 3), T(1, 3), T(2, 3));
}

std::optional<Eigen::Matrix4d> parse_estimate(const std::string& text) {
  std::istringstream in(text);
  double v[7];
  for (double& x : v) {
    if (!(in >> x) || !std::isfinite(x)) return std::nullopt;
  }
  std::string rest;
  if (in >> rest) return std::nullopt;
  Eigen::Quaterniond q(v[0], v[1], v[2], v[3]);
  if (!(q.norm() > 0.5)) return std::nullopt;
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = q.normalized().toRotationMatrix();
  T.topRightCorner<3, 1>() = Eigen::Vector3d(v[4], v[5], v[6]);
  return T;
}

void apply_method_consensus(std::vector<ResultRow>& rows, const ConsensusBounds& b) {
  std::map<std::string, std::vector<std::size_t>> groups;
  for (std::size_t i = 0; i < rows.size(); ++i)
    groups[rows[i].text("patient") + "/" + rows[i].text("scenario")].push_back(i);
  const Eigen::Vector4d probe(0.0, 0.0, b.probe_depth_mm, 1.0);
  for (const auto& [key, members] : groups) {
    std::map<std::size_t, std::vector<std::string>> added;
    for (const char* side : {"left", "right"}) {
      const std::string s = side;
      std::vector<std::pair<std::size_t, Eigen::Matrix4d>> est;
      for (const std::size_t i : members) {
        if (rows[i].text("status") != "ok") continue;
        if (const auto T = parse_estimate(rows[i].text("estimate_" + s))) est.emplace_back(i, *T);
      }
      if (est.size() < 3) continue;
      // Each pair's distance in units of the bounds: rotation and displacement both count.
      const auto distance = [&](const Eigen::Matrix4d& x, const Eigen::Matrix4d& y) {
        return rotation_distance_deg(x, y) / b.max_deviation_deg +
               (x * probe - y * probe).head<3>().norm() / b.max_deviation_mm;
      };
      std::size_t medoid = 0;
      double best = INFINITY;
      for (std::size_t a = 0; a < est.size(); ++a) {
        double sum = 0.0;
        for (std::size_t c = 0; c < est.size(); ++c) sum += distance(est[a].second, est[c].second);
        if (sum < best) best = sum, medoid = a;
      }
      const Eigen::Matrix4d& M = est[medoid].second;
      std::vector<std::pair<double, double>> dev;
      std::size_t agree = 0;
      for (const auto& [i, T] : est) {
        const double deg = rotation_distance_deg(T, M);
        const double mm = (T * probe - M * probe).head<3>().norm();
        dev.emplace_back(deg, mm);
        if (deg <= b.max_deviation_deg && mm <= b.max_deviation_mm) ++agree;
      }
      const bool consensus = 2 * agree >= est.size() + 1;  // more than half
      for (std::size_t k = 0; k < est.size(); ++k) {
        ResultRow& r = rows[est[k].first];
        r.set("method_deviation_" + s + "_deg", dev[k].first);
        r.set("method_deviation_" + s + "_mm", dev[k].second);
        r.set("methods_agree_" + s, fmt::format("{}/{}", agree, est.size()));
        if (!consensus) {
          added[est[k].first].push_back(
              fmt::format("{}: {} ({} of {} methods agree)", s, kNoConsensus, agree, est.size()));
        } else if (dev[k].first > b.max_deviation_deg || dev[k].second > b.max_deviation_mm) {
          added[est[k].first].push_back(
              fmt::format("{}: {} ({:.1f} deg, {:.0f} mm from the "
                          "consensus of {})",
                          s, kDisagree, dev[k].first, dev[k].second, agree));
        }
      }
    }
    for (const std::size_t i : members) {
      ResultRow& r = rows[i];
      if (r.text("status") != "ok" || r.text("suspect").empty()) continue;
      std::vector<std::string> reasons = own_reasons(r.text("suspect_reasons"));
      const auto it = added.find(i);
      if (it != added.end()) reasons.insert(reasons.end(), it->second.begin(), it->second.end());
      std::string text;
      for (const auto& x : reasons) text += (text.empty() ? "" : "; ") + x;
      r.set("suspect_reasons", text);
      r.set_flag("suspect", !reasons.empty());
    }
  }
}

}  // namespace tb::reports
