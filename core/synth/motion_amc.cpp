// amc:FILE motions: a real CMU clip retargeted to the subject by bone role and freedom name,
// centred on its mean pose and scaled down so that no bone moves more than its amplitude (by
// default wobble's).
#include <algorithm>
#include <cmath>

#include "core/body/asf_amc.hpp"
#include "core/synth/motion.hpp"
#include "core/util/error.hpp"

namespace tt::synth {

std::vector<Eigen::VectorXd> amc_motion(const Subject& subject, const fs::path& amc, int frames,
                                        const MotionAmplitude& amplitude) {
  if (!fs::exists(amc)) input_error("--motion amc:" + amc.string() + ": no such file");
  const body::AsfSkeleton asf = body::read_asf(asf_for_amc(amc).string());
  const body::AmcMotion clip = body::read_amc(amc.string(), asf);
  if (clip.size() < 2) input_error(amc.string() + ": the clip has fewer than 2 frames");
  // A window of the clip: every `stride`-th frame (at most 8, i.e. 15 fps from CMU's 120).
  const int total = static_cast<int>(clip.size());
  const int stride = std::clamp(total / std::max(frames, 1), 1, 8);
  auto clip_frame = [&](int t) { return clip.frames[static_cast<size_t>(std::min(t * stride, total - 1))]; };
  const body::Skeleton& cs = asf.skeleton;
  Eigen::VectorXd mean = Eigen::VectorXd::Zero(cs.dof_count());
  for (int t = 0; t < frames; ++t) mean += clip_frame(t);
  mean /= frames;

  const body::Skeleton& sk = subject.model.skeleton;
  std::vector<Eigen::VectorXd> out(static_cast<size_t>(frames), subject.base_pose);
  const std::vector<RoleOf> roles = bone_roles(sk), clip_roles = bone_roles(cs);
  for (int b = 0; b < sk.bone_count(); ++b) {
    const RoleOf role = roles[b];
    const double amp = amplitude_deg(amplitude, role.role);
    if (amp <= 0) continue;
    // Clip bones of the same role and side (CMU has lowerback + upperback, lowerneck + upperneck).
    std::vector<int> sources;
    for (int c = 0; c < cs.bone_count(); ++c) {
      const RoleOf r = clip_roles[c];
      if (r.role == role.role && r.side == role.side) sources.push_back(c);
    }
    const int off = sk.dof_offset(b);
    std::vector<std::pair<int, std::vector<int>>> map;  // subject θ index -> clip θ indices
    for (size_t k = 0; k < sk.bones[b].dofs.size(); ++k) {
      const body::Dof& d = sk.bones[b].dofs[k];
      if (d.type != body::DofType::kRotation) continue;
      std::vector<int> from;
      for (int c : sources)
        for (size_t q = 0; q < cs.bones[c].dofs.size(); ++q)
          if (cs.bones[c].dofs[q].name() == d.name()) from.push_back(cs.dof_offset(c) + static_cast<int>(q));
      if (!from.empty()) map.emplace_back(off + static_cast<int>(k), from);
    }
    if (map.empty()) continue;
    std::vector<std::vector<double>> delta(map.size(), std::vector<double>(static_cast<size_t>(frames), 0.0));
    double peak = 0;
    for (size_t m = 0; m < map.size(); ++m)
      for (int t = 0; t < frames; ++t) {
        double v = 0;
        for (int i : map[m].second) v += clip_frame(t)[i] - mean[i];
        delta[m][static_cast<size_t>(t)] = v;
        peak = std::max(peak, std::abs(v));
      }
    const double scale = peak > amp ? amp / peak : 1.0;  // small motion
    for (size_t m = 0; m < map.size(); ++m)
      for (int t = 0; t < frames; ++t) out[static_cast<size_t>(t)][map[m].first] += scale * delta[m][static_cast<size_t>(t)];
  }
  for (auto& th : out) th = sk.clamp(th);
  return out;
}

}  // namespace tt::synth
