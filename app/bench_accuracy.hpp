#pragma once
// `turntable bench --accuracy`: the accuracy suite of issue "No limb lost". A fixed matrix of
// synthetic captures (bodies x arm poses x motions x camera layouts x seeds, realistic
// rendering with masks taken from the rendered images) is generated and reconstructed, each
// run as a child process; every row of the table gives plain SFS, the refined model, the
// still-subject ceiling (plain SFS of the same body and pose standing still, from the matrix's
// still case), area-weighted ground-truth distances, per-part p90 and completeness, and time.
#include <filesystem>
#include <string>
#include <vector>

namespace tt::app {

struct AccuracyArgs {
  std::filesystem::path out;          // captures, projects, accuracy.json and accuracy.md
  std::string cases;                  // only cases whose name contains one of these (comma-separated)
  int seeds = 1;                      // motion seeds of the moving cases
  bool quick = false;                 // A-pose, standard layout, still and wobble only
  std::string noise = "none";         // every capture's noise: none | masks (the masks' only) | realistic
  bool json = false;                  // print accuracy.json instead of the table
  std::vector<std::string> reconstruct_args;  // extra flags for every `turntable reconstruct`
};

/// Runs the suite; 0 when it ran (whatever the figures), 2 for bad arguments.
int run_accuracy(const AccuracyArgs& a);

}  // namespace tt::app
