#include "pipeline/cloud/point_cloud.hpp"

#include "pipeline/io/camera_model.hpp"

namespace tb::cloud {

Eigen::Vector3f ViewCloud::centroid() const {
  Eigen::Vector3d s = Eigen::Vector3d::Zero();
  for (const auto& p : points) s += p.cast<double>();
  if (points.empty()) return Eigen::Vector3f::Zero();
  return (s / static_cast<double>(points.size())).cast<float>();
}

ViewCloud back_project(const cv::Mat& depth, const cv::Mat& mask, const io::Calibration& calib,
                       const cv::Mat& aligned) {
  CV_Assert(depth.type() == CV_16UC1);
  CV_Assert(mask.empty() || (mask.type() == CV_8UC1 && mask.size() == depth.size()));
  CV_Assert(aligned.empty() || (aligned.type() == CV_8UC3 && aligned.size() == depth.size()));
  const io::CameraModel cam(calib.depth);
  const auto rays_table = io::DepthRayTable::shared(cam);
  const io::DepthRayTable& rays = *rays_table;
  ViewCloud c;
  c.grid = {depth.cols, depth.rows, calib.depth.fx, calib.depth.fy, calib.depth.cx, calib.depth.cy};
  for (int y = 0; y < depth.rows; ++y) {
    for (int x = 0; x < depth.cols; ++x) {
      const std::uint16_t d = depth.at<std::uint16_t>(y, x);
      if (d == 0 || (!mask.empty() && !mask.at<std::uint8_t>(y, x))) continue;
      c.points.push_back(rays.point(x, y, static_cast<float>(d * calib.depth_unit_mm)));
      c.pixels.push_back(y * depth.cols + x);
      if (!aligned.empty()) {
        const cv::Vec3b& b = aligned.at<cv::Vec3b>(y, x);
        c.rgb.push_back({b[2], b[1], b[0]});
      }
    }
  }
  return c;
}

ViewCloud select(const ViewCloud& cloud, const std::vector<bool>& keep) {
  ViewCloud out;
  const bool grid = cloud.has_grid();
  if (grid) out.grid = cloud.grid;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (i >= keep.size() || !keep[i]) continue;
    out.points.push_back(cloud.points[i]);
    if (grid) out.pixels.push_back(cloud.pixels[i]);
    if (!cloud.rgb.empty()) out.rgb.push_back(cloud.rgb[i]);
    if (!cloud.normals.empty()) out.normals.push_back(cloud.normals[i]);
  }
  return out;
}

}  // namespace tb::cloud
