#include "pipeline/cloud/color_depth.hpp"

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "pipeline/io/camera_model.hpp"

namespace tb::cloud {

cv::Mat align_color_to_depth(const cv::Mat& depth, const cv::Mat& color,
                             const io::Calibration& calib, cv::Mat* valid) {
  CV_Assert(depth.type() == CV_16UC1 && color.type() == CV_8UC3);
  const io::CameraModel depth_cam(calib.depth), color_cam(calib.color);
  const auto rays_table = io::DepthRayTable::shared(depth_cam);  // the rays back_project() uses
  const io::DepthRayTable& rays = *rays_table;
  const Eigen::Matrix3d R = calib.T_color_depth.topLeftCorner<3, 3>();
  const Eigen::Vector3d t = calib.T_color_depth.topRightCorner<3, 1>();
  cv::Mat out = cv::Mat::zeros(depth.size(), CV_8UC3);
  cv::Mat ok = cv::Mat::zeros(depth.size(), CV_8UC1);
#pragma omp parallel for schedule(dynamic, 8)
  for (int y = 0; y < depth.rows; ++y) {
    for (int x = 0; x < depth.cols; ++x) {
      const double z = depth.at<std::uint16_t>(y, x) * calib.depth_unit_mm;
      if (z <= 0.0) continue;
      const Eigen::Vector3d p_color =
          R * rays.point(x, y, static_cast<float>(z)).cast<double>() + t;
      Eigen::Vector2d c;
      if (p_color.z() <= 0.0 || !color_cam.project_in_model(p_color, c)) continue;
      const double cx = c.x(), cy = c.y();
      if (cx < 0.0 || cy < 0.0 || cx > color.cols - 1.0 || cy > color.rows - 1.0) continue;
      const int x0 = std::min(static_cast<int>(cx), color.cols - 2),
                y0 = std::min(static_cast<int>(cy), color.rows - 2);
      const double ax = cx - x0, ay = cy - y0;
      cv::Vec3b& o = out.at<cv::Vec3b>(y, x);
      for (int ch = 0; ch < 3; ++ch) {
        const double v = (1 - ay) * ((1 - ax) * color.at<cv::Vec3b>(y0, x0)[ch] +
                                     ax * color.at<cv::Vec3b>(y0, x0 + 1)[ch]) +
                         ay * ((1 - ax) * color.at<cv::Vec3b>(y0 + 1, x0)[ch] +
                               ax * color.at<cv::Vec3b>(y0 + 1, x0 + 1)[ch]);
        o[ch] = static_cast<std::uint8_t>(std::lround(v));
      }
      ok.at<std::uint8_t>(y, x) = 255;
    }
  }
  if (valid) *valid = ok;
  return out;
}

void GrabCutParams::validate() const {
  if (iterations < 1 || iterations > 50)
    throw std::invalid_argument("grabcut.iterations must be in [1, 50]");
  if (sure_margin_px < 1 || sure_margin_px > 100)
    throw std::invalid_argument("grabcut.sure_margin_px must be in [1, 100]");
}

cv::Mat grabcut_refine(const cv::Mat& aligned, const cv::Mat& depth_mask, const GrabCutParams& p) {
  p.validate();
  CV_Assert(aligned.type() == CV_8UC3 && depth_mask.type() == CV_8UC1 &&
            aligned.size() == depth_mask.size());
  if (cv::countNonZero(depth_mask) == 0) return depth_mask.clone();
  const cv::Mat disk = cv::getStructuringElement(
      cv::MORPH_ELLIPSE, cv::Size(2 * p.sure_margin_px + 1, 2 * p.sure_margin_px + 1));
  cv::Mat inner, outer;
  cv::erode(depth_mask, inner, disk);
  cv::dilate(depth_mask, outer, disk);
  cv::Mat gc(depth_mask.size(), CV_8UC1, cv::Scalar(cv::GC_BGD));
  gc.setTo(cv::GC_PR_BGD, outer);
  gc.setTo(cv::GC_PR_FGD, depth_mask);
  gc.setTo(cv::GC_FGD, inner);
  if (cv::countNonZero(inner) == 0 || cv::countNonZero(gc == cv::GC_BGD) == 0)
    return depth_mask.clone();
  // GrabCut works in the bounding box of the uncertain region only: cheaper, same result.
  const cv::Rect r = ((cv::boundingRect(outer) + cv::Size(4, 4)) - cv::Point(2, 2)) &
                     cv::Rect(0, 0, gc.cols, gc.rows);
  cv::Mat sub = gc(r).clone();
  if (cv::countNonZero(sub == cv::GC_BGD) == 0) return depth_mask.clone();
  cv::Mat bgd, fgd;
  // GrabCut seeds its colour models with k-means on OpenCV's thread-local RNG, whose state
  // depends on what the thread ran before: reset it so that the same view always gives the same
  // mask, whichever sweep worker computes it (a resumed sweep must equal an uninterrupted one).
  cv::theRNG().state = 0x2545F4914F6CDD1DULL;
  cv::grabCut(aligned(r), sub, cv::Rect(), bgd, fgd, p.iterations, cv::GC_INIT_WITH_MASK);
  cv::Mat out = cv::Mat::zeros(depth_mask.size(), CV_8UC1);
  out(r).setTo(255, (sub == cv::GC_FGD) | (sub == cv::GC_PR_FGD));
  return out & outer;
}

}  // namespace tb::cloud
