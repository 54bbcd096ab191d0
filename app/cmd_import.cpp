// turntable import: a published multi-view set (projection matrices or Middlebury par files and
// their images) into a capture folder.
#include <cstdio>
#include <iostream>

#include <nlohmann/json.hpp>

#include "app/command.hpp"
#include "core/calib/import_views.hpp"
#include "core/util/error.hpp"

namespace {

struct ImportArgs {
  std::string pmatrices, middlebury, images, out;
  bool json = false;
};

tt::app::Registrar reg(
    "import", "Make a capture folder from a multi-view set: per-view projection matrices or Middlebury par files",
    [](CLI::App& sub) -> tt::app::RunFn {
      auto a = std::make_shared<ImportArgs>();
      auto* pm = sub.add_option("--pmatrices", a->pmatrices, "Text file: a line naming each view, then the 3 rows of its P")
                     ->check(CLI::ExistingFile);
      auto* mb = sub.add_option("--middlebury", a->middlebury, "Middlebury *_par.txt (name k11..k33 r11..r33 t1 t2 t3)")
                     ->check(CLI::ExistingFile);
      pm->excludes(mb);
      sub.add_option("--images", a->images, "Folder of the views' images (by name, else in sorted order)")
          ->required()
          ->check(CLI::ExistingDirectory);
      sub.add_option("--out", a->out, "Capture folder to write")->required();
      sub.add_flag("--json", a->json, "Print the report as JSON");
      return [a]() -> int {
        if (a->pmatrices.empty() && a->middlebury.empty()) tt::input_error("import: give --pmatrices FILE or --middlebury FILE");
        const auto views = a->pmatrices.empty() ? tt::calib::read_middlebury_par(a->middlebury)
                                                : tt::calib::read_projection_matrices(a->pmatrices);
        const auto rep = tt::calib::import_views(views, a->images, a->out);
        for (const auto& n : rep.notes) std::fprintf(stderr, "note: %s\n", n.c_str());
        if (a->json) {
          std::cout << nlohmann::json{{"out", a->out},           {"views", views.size()},   {"one_camera", rep.one_camera},
                                      {"ring", rep.ring},         {"mirrored", rep.mirrored}, {"notes", rep.notes}}
                           .dump(2)
                    << "\n";
        } else {
          std::printf("%zu views -> %s (%s%s)\n", views.size(), a->out.c_str(),
                      rep.one_camera ? "one camera, a frame per view" : "a camera per view",
                      rep.ring ? "; the ring's axis is the table's z" : "");
        }
        return 0;
      };
    });

}  // namespace
