#pragma once
/// \file calib/calibration.hpp
/// The Ceres fit of link length, yaw joint zero offsets and the two rigid bodies' poses on the robot: the
/// umbrella header, which includes all of it.
///
/// Tutorial
/// --------
///     auto cfg = snakecpp::config::load_file("robot.toml");
///     auto result = snakecpp::calib::run_calibration(cfg, "take.csv", "joints.csv");
///     std::ofstream out("calib.toml");
///     snakecpp::calib::write_calibration_toml(out, result);      // [calibration] table; a config can include it
///
/// The parts, in the order the data go through them (docs/calibration.md has the model, the gauge and the checks):
///
///     error.hpp            CalibrationError: the inputs cannot support a fit
///     parameters.hpp       the n + 7 unknowns, their names, and which of them are held (the gauge)
///     sample.hpp           one aligned sample: readings, measured relative pose, noise weights
///     alignment.hpp        joint log and mocap take -> samples, with what was dropped and why
///     residual.hpp         predicted - measured relative pose, and the Ceres cost functor (templated for Jets)
///     noise_model.hpp      each sample's 3 x 3 covariance and its whitening
///     manifold.hpp         SO(2) for the rigid bodies' yaws
///     problem.hpp          the Ceres problem: parameter blocks, holds, bounds, manifolds, loss
///     identifiability.hpp  the combinations of parameters the data cannot separate
///     fit.hpp              calibrate(): two passes, covariance, statistics; run_calibration() from the files
///     result_toml.hpp      the result as a [calibration] table
///
/// One concept per header, so that each can be read and tested by itself: the residual and the noise model do not
/// know how the files were read, nor the alignment how the fit is solved. Include this header to use the
/// calibration; include a part to work on it.
///
/// \warning sigma is honest only if the noise model ([calibration] sigma_position, sigma_yaw, encoder_resolution)
/// is; with sigma_scale = "chi2" (default) sigma is inflated by sqrt(reduced chi^2) when that exceeds 1.
#include "snakecpp/calib/alignment.hpp"
#include "snakecpp/calib/error.hpp"
#include "snakecpp/calib/fit.hpp"
#include "snakecpp/calib/identifiability.hpp"
#include "snakecpp/calib/manifold.hpp"
#include "snakecpp/calib/noise_model.hpp"
#include "snakecpp/calib/parameters.hpp"
#include "snakecpp/calib/problem.hpp"
#include "snakecpp/calib/residual.hpp"
#include "snakecpp/calib/result_toml.hpp"
#include "snakecpp/calib/sample.hpp"
