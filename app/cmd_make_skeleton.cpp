// turntable make-skeleton --asf FILE --out FILE: derives the default tracking skeleton (paper
// Table 1 plus neck and head, 34 freedoms, table frame) from a CMU ASF skeleton (subject 01) and
// writes it as JSON; assets/skeleton/default.json is made this way.
#include <filesystem>
#include <iostream>

#include "app/command.hpp"
#include "core/body/asf_amc.hpp"
#include "core/body/default_skeleton.hpp"
#include "core/util/file_io.hpp"

namespace {
tt::app::Registrar reg(
    "make-skeleton", "Derive the default tracking skeleton (Table 1 + neck, head) from a CMU ASF file",
    [](CLI::App& sub) -> tt::app::RunFn {
      auto asf = std::make_shared<std::string>();
      auto out = std::make_shared<std::string>();
      sub.add_option("--asf", *asf, "CMU ASF skeleton (e.g. cmu_mocap/01.asf)")->required();
      sub.add_option("--out", *out, "Output JSON (e.g. assets/skeleton/default.json)")->required();
      return [asf, out] {
        const auto cmu = tt::body::read_asf(*asf);
        const auto s = tt::body::make_default_skeleton(cmu);
        auto j = tt::body::skeleton_to_json(s);
        j["source"] = "CMU subject skeleton " + std::filesystem::path(*asf).filename().string() +
                      " (mocap.cs.cmu.edu; the database was created with funding from NSF EIA-0196217)";
        j["generated_by"] = "turntable make-skeleton";
        j["frame"] = "table frame: z up, metres, subject faces -y, its left is +x, toe tips on z = 0, "
                     "pelvis at x = y = 0; zero pose = CMU rest pose (T-pose)";
        tt::write_json_atomic(*out, j);
        std::cout << "wrote " << *out << ": " << s.bone_count() << " bones, " << s.dof_count() << " freedoms\n";
        return 0;
      };
    });
}  // namespace
