#pragma once
// The evaluation's figure (OpenCV drawing, no display): left, the distribution of epsilon per planner
// (one dot per trial, a quartile box, the median) on a log axis with the catch radius marked; right,
// the success rates with their 95 % Wilson intervals. Titled with the scene and the trial count, so
// that it reads without the table. When a planner forecast p_catch, a strip of 400 px below holds
// its reliability diagrams at the calibration ticks (the image is then height + 400 px tall).
#include <string>

#include <opencv2/core.hpp>

#include "app/eval/result.hpp"

namespace bc::eval {

// The figure as a BGR image (CV_8UC3) of width x height px.
cv::Mat render_plot(const EvalResult& result, int width = 1200, int height = 600);

// Renders and writes the PNG whole or not at all (a temporary name, then a rename). False on failure.
bool write_plot(const EvalResult& result, const std::string& path, int width = 1200, int height = 600);

}  // namespace bc::eval
