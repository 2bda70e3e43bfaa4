// A method beyond the thesis, added the way a method developer adds one: this file plus the
// line TB_METHOD(SYM) in methods.def (files under methods/ are built without being listed).
// Symmetric point-to-plane ICP (Rusinkiewicz 2019): the residual is measured along the sum of both
// points' normals, which converges faster than point-to-plane and tolerates poorer initial
// alignment.
#include <pcl/registration/icp.h>

#include "pipeline/registration/pcl_run.hpp"

namespace tb::reg {

MethodInfo make_info_SYM() {
  using Reg = pcl::IterativeClosestPointWithNormals<detail::PointN, detail::PointN, double>;
  auto params = common_params();
  params.push_back(detail::normal_k_param());
  return {"SYM",
          "symmetric point-to-plane ICP (Rusinkiewicz 2019), pcl::IterativeClosestPointWithNormals "
          "with the symmetric objective",
          params, [](const Params& p) -> std::unique_ptr<Method> {
            return std::make_unique<detail::NormalMethod<Reg>>(
                p, [](Reg& r, const Params&) { r.setUseSymmetricObjective(true); });
          }};
}

}  // namespace tb::reg
