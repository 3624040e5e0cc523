#include "app/simulate_command.h"

#include <CLI/CLI.hpp>

#include "app/commands.h"
#include "app/paths.h"
#include "core/error.h"
#include "core/session_io.h"

namespace spherecal {

void AddSimulateOptions(CLI::App* simulate, SimulateCommandOptions* o) {
  simulate
      ->add_option("--preset", o->sim.preset,
                   "Cell preset: paper, near-centre or verify (only --extra-orientations poses)")
      ->capture_default_str();
  simulate->add_option("--out", o->out, "Output session folder")->required();
  simulate->add_option("--seed", o->sim.seed, "Random seed")->capture_default_str();
  simulate->add_flag("--noise-free", o->sim.noise_free, "No noise at all");
  simulate->add_option("--convention", o->convention, "Pose convention of session.json")
      ->capture_default_str();
  simulate->add_option("--units", o->sim.units, "mm or m")->capture_default_str();
  simulate
      ->add_option("--profile-axes", o->profile_axes,
                   "Sensor axes of the profile columns, e.g. y,z")
      ->capture_default_str();
  simulate->add_option("--sensor-noise", o->sim.sensor_noise_mm, "Point noise sigma, mm")
      ->capture_default_str();
  simulate
      ->add_option("--robot-repeatability", o->sim.robot_repeatability_mm,
                   "Random position error sigma per pose, mm")
      ->capture_default_str();
  simulate
      ->add_option("--robot-error", o->sim.robot_error_mm,
                   "Pose-dependent position error amplitude, mm")
      ->capture_default_str();
  simulate
      ->add_option("--robot-orientation-error", o->sim.robot_orientation_error_deg,
                   "Orientation error sigma per pose, deg")
      ->capture_default_str();
  simulate->add_option("--outliers", o->sim.outlier_fraction, "Fraction of spurious points")
      ->capture_default_str();
  simulate->add_flag("--background", o->sim.background, "Also measure the table plane");
  simulate
      ->add_option("--extra-orientations", o->sim.extra_orientations,
                   "Extra samples at random orientations")
      ->capture_default_str();
  simulate->add_flag("--record-side", o->sim.record_side,
                     "Write each sample's side into session.json");
  simulate
      ->add_option("--steps-per-group", o->sim.steps_per_group, "Translation steps per orientation")
      ->capture_default_str();
  // Faults, to see what the verdict says of them.
  simulate
      ->add_option("--radius-error", o->sim.radius_error,
                   "Fault: session.json's radius is the true one times (1 + this)")
      ->capture_default_str();
  simulate
      ->add_option("--profile-scale-error", o->sim.profile_scale_error,
                   "Fault: profiles scaled by (1 + this)")
      ->capture_default_str();
  simulate
      ->add_option("--bump-mm", o->sim.bump_mm,
                   "Fault: sensor moved on the flange after half the samples, mm")
      ->capture_default_str();
  simulate->add_option("--bump-deg", o->sim.bump_deg, "Fault: ... and rotated, deg")
      ->capture_default_str();
  simulate
      ->add_option("--move-mm", o->sim.move_mm,
                   "The sensor moved on the flange for every sample (a crash), mm")
      ->capture_default_str();
  simulate->add_option("--move-deg", o->sim.move_deg, "... and rotated, deg")
      ->capture_default_str();
  simulate->add_flag("--force", o->force, "Replace an existing output folder");
}

int RunSimulateCommand(SimulateCommandOptions o, std::ostream& out) {
  auto convention = ParsePoseConvention(o.convention);
  if (!convention) throw InputError("--convention: '" + o.convention + "' is unknown");
  o.sim.convention = *convention;
  o.sim.profile_axes = ParseProfileAxesFlag(o.profile_axes);
  const SimulatedSession s = Simulate(o.sim);
  WriteSession(s.session, o.out, o.force, {{"truth.json", s.truth.ToJson(o.sim.units)}});
  out << "wrote " << o.out << ": " << s.session.samples.size() << " samples, truth.json\n";
  return kExitOk;
}

}  // namespace spherecal
