#pragma once
// Small PNG line plots for the report (energy per iteration, paper Fig. 8; held-out Jaccard per frame).
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace tt::pipeline {

struct PlotSeries {
  std::string label;
  std::vector<double> y;       // x = 0, 1, 2, ... unless x is given
  std::vector<double> x;
  cv::Scalar color{0, 0, 0};   // BGR
};

cv::Mat line_plot(const std::string& title, const std::string& x_label, const std::string& y_label,
                  const std::vector<PlotSeries>& series, int width = 720, int height = 420);

void write_png_atomic(const std::filesystem::path& path, const cv::Mat& image);

}  // namespace tt::pipeline
