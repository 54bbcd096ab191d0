// Micro-benchmarks of the pipeline's kernels not covered by track_bench.cpp / hull_bench.cpp
// (issue "Benchmarks"):
//  - LBS (Eq. 2) of exactly 30,000 vertices: the mannequin's rest vertices and weights repeated
//    (cyclically, each copy displaced by 1 mm) up to 30k; the cost of LBS is per vertex, so the
//    repetition measures the same kernel as a 30k-vertex body;
//  - one bone-heat solve (cotangent Laplacian + visibility + LDLT + one solve per bone) on the
//    mannequin's rest mesh with the default skeleton at θ = 0, with the phases as counters;
//  - the cotangent Laplacian assembly alone, on the same mesh.
// Run: tt_microbench --benchmark_filter='Lbs30k|BoneHeat|Cotangent'
#include <benchmark/benchmark.h>

#include "core/body/bone_heat.hpp"
#include "core/body/skinning.hpp"
#include "core/synth/synth.hpp"

namespace {

using namespace tt;

void BM_Lbs30kVertices(benchmark::State& state) {
  const auto& subj = synth::mannequin();
  const auto& m = subj.model;
  constexpr size_t kN = 30000;
  std::vector<geometry::Vec3f> rest;
  body::SkinWeights w;
  rest.reserve(kN);
  for (size_t i = 0; i < kN; ++i) {
    const size_t k = i % m.rest.vertices.size();
    const float shift = 0.001f * static_cast<float>(i / m.rest.vertices.size());
    rest.push_back(m.rest.vertices[k] + geometry::Vec3f(shift, 0, 0));
    w.bone.push_back(m.weights.bone[k]);
    w.weight.push_back(m.weights.weight[k]);
  }
  const auto H = body::skinning_transforms(m.skeleton, body::forward_kinematics(m.skeleton, subj.base_pose));
  for (auto _ : state) {
    auto v = body::skin_vertices(rest, w, H);
    benchmark::DoNotOptimize(v.data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(kN));
  state.counters["vertices"] = static_cast<double>(kN);
  state.counters["bones"] = static_cast<double>(m.skeleton.bone_count());
}
BENCHMARK(BM_Lbs30kVertices)->Unit(benchmark::kMicrosecond);

void BM_BoneHeatSolve(benchmark::State& state) {
  const auto& m = synth::mannequin().model;
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(m.skeleton.dof_count());
  body::BoneHeatReport rep;
  for (auto _ : state) {
    auto r = body::bone_heat_weights(m.rest, m.skeleton, zero);
    benchmark::DoNotOptimize(r.weights.weight.data());
    rep = r.report;
  }
  state.counters["vertices"] = rep.vertices;
  state.counters["bones"] = rep.bones;
  state.counters["visibility_s"] = rep.seconds_visibility;
  state.counters["factor_s"] = rep.seconds_factor;
  state.counters["solve_s"] = rep.seconds_solve;
}
BENCHMARK(BM_BoneHeatSolve)->Unit(benchmark::kMillisecond)->Iterations(2)->UseRealTime();

void BM_CotangentLaplacian(benchmark::State& state) {
  const auto& m = synth::mannequin().model;
  std::vector<Eigen::Triplet<double>> L;
  std::vector<double> area;
  for (auto _ : state) {
    L.clear();
    area.clear();
    body::cotangent_laplacian(m.rest, L, area);
    benchmark::DoNotOptimize(L.data());
  }
  state.counters["vertices"] = static_cast<double>(m.rest.vertices.size());
  state.counters["triplets"] = static_cast<double>(L.size());
}
BENCHMARK(BM_CotangentLaplacian)->Unit(benchmark::kMillisecond);

}  // namespace
