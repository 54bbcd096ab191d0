// Subjects by kind: the built-in mannequin on the default skeleton, and the real bodies of the
// shared data folder through the body room's loaders; plus the subject-resolving generate().
#include <cstdlib>
#include <mutex>

#include "core/body/rigged_body.hpp"
#include "core/synth/mannequin.hpp"
#include "core/synth/subject.hpp"
#include "core/synth/synth.hpp"
#include "core/util/error.hpp"

namespace tt::synth {

SubjectKind parse_subject(const std::string& s, fs::path* file) {
  if (s == "mannequin") return SubjectKind::kMannequin;
  if (s == "makehuman") return SubjectKind::kMakeHuman;
  if (s == "cesiumman") return SubjectKind::kCesiumMan;
  if (s.rfind("gltf:", 0) == 0 && s.size() > 5) {
    if (file) *file = s.substr(5);
    return SubjectKind::kGltf;
  }
  input_error("--subject: unknown subject '" + s + "' (expected mannequin, makehuman, cesiumman or gltf:FILE)");
}

std::string subject_name(SubjectKind k) {
  switch (k) {
    case SubjectKind::kMannequin: return "mannequin";
    case SubjectKind::kMakeHuman: return "makehuman";
    case SubjectKind::kCesiumMan: return "cesiumman";
    case SubjectKind::kGltf: return "gltf";
  }
  return "?";
}

fs::path shared_data_dir(const fs::path& fallback) {
  if (const char* e = std::getenv("TT_SHARED_DATA"); e && *e) return e;
  return fallback;
}

namespace {

void require_file(const fs::path& p, const std::string& subject, const fs::path& shared) {
  if (shared.empty())
    input_error("--subject " + subject + ": the shared data folder is not known (set TT_SHARED_DATA)");
  if (!fs::exists(p))
    input_error("--subject " + subject + ": " + p.string() + " is absent (shared data folder " + shared.string() +
                ", set TT_SHARED_DATA to another)");
}

Subject from_rigged(const std::string& name, body::RiggedBody rb) {
  Subject s;
  s.name = name;
  s.model = std::move(rb.model);
  s.texture = rb.texture;
  if (s.texture.empty() || s.model.rest.uvs.size() != s.model.rest.vertices.size()) {
    s.texture = cv::Mat();
    paint_by_roles(s.model);
  }
  s.base_pose = base_pose(s.model.skeleton);
  return s;
}

}  // namespace

Subject load_subject(SubjectKind kind, const fs::path& shared_data, const fs::path& file) {
  if (kind == SubjectKind::kGltf) {
    if (!fs::exists(file)) input_error("--subject gltf:" + file.string() + ": no such file");
    return from_rigged(file.stem().string(), body::load_gltf_body(file));
  }
  const fs::path shared = shared_data_dir(shared_data);
  switch (kind) {
    case SubjectKind::kMannequin: return mannequin();
    case SubjectKind::kMakeHuman: {
      const body::MakeHumanFiles files = body::MakeHumanFiles::in(shared / "makehuman");
      for (const fs::path& p : {files.obj, files.skeleton, files.reference_skeleton, files.weights})
        require_file(p, "makehuman", shared);
      return from_rigged("makehuman", body::load_makehuman(files));
    }
    case SubjectKind::kCesiumMan: {
      const fs::path glb = shared / "gltf_samples" / "CesiumMan.glb";
      require_file(glb, "cesiumman", shared);
      return from_rigged("cesiumman", body::load_gltf_body(glb));
    }
    case SubjectKind::kGltf: break;
  }
  input_error("unknown subject");
}

SynthResult generate(const SynthOptions& o, const fs::path& out, const JobContext& ctx) {
  ctx.report(0.0, "synth", "subject " + subject_name(o.subject));
  if (o.subject == SubjectKind::kMannequin) return generate(o, mannequin(), out, ctx);
  return generate(o, load_subject(o.subject, o.shared_data, o.subject_file), out, ctx);
}

}  // namespace tt::synth
