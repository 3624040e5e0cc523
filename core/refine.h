// The one Ceres refinement routine of the hand-eye solves (SolveEiv, SolvePointFit, Verify's
// change estimate): the solver set-up from RefineOptions, cancellation and progress, and the
// convergence check. Internal to core (it exposes Ceres types).
#pragma once

#include <atomic>
#include <string>

#include <ceres/ceres.h>

#include "core/hand_eye.h"
#include "core/methods.h"

namespace spherecal {

// The loss `loss` at `scale`; nullptr (plain least squares) for kNone or a scale <= 0. The
// caller owns it and passes it to every residual block of one problem.
ceres::LossFunction* MakeLoss(RobustLoss loss, double scale);

// Problem options for one loss shared by many residual blocks and owned by the caller.
ceres::Problem::Options ProblemSharingLosses();

// Throws SolveCancelled when `flag` is set (it may be null).
void ThrowIfCancelled(const std::atomic<bool>* flag);

// Solves `problem` from its current parameter values with `linear_solver` (one thread), the
// iteration cap and tolerances of `options`, counting iterations into options.iterations and
// stopping when options.cancel is set. Returns Ceres' summary of a solve that converged.
// Throws SolveCancelled when cancelled; CalibrationError "<what> failed: ..." when Ceres
// found no usable solution, or "<what> did not converge within N iterations (...)" when it
// stopped at the cap with the cost still changing by 1e-6 of itself per iteration or more
// (a solve stopped at the cap with a smaller change is at its minimum for every purpose of a
// calibration and is accepted).
ceres::Solver::Summary Refine(ceres::Problem* problem, ceres::LinearSolverType linear_solver,
                              const RefineOptions& options, const std::string& what);

}  // namespace spherecal
