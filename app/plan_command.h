// `spherecal plan`: flange poses that make the calibration accurate (core/plan.h), written as
// a robot program in the cell's language (core/program_writer.h) that `spherecal import` reads
// back, and DIR/plan.json (spherecal-plan/1: the poses as session.json's samples[].pose, each
// pose's expected r/R, the predicted 1 sigma of the hand-eye and that of the paper's plan with
// as many poses). Exit 2 on bad input, 3 when the limits leave too few poses.
#pragma once

#include <ostream>
#include <string>

namespace CLI {
class App;
}

namespace spherecal {

struct PlanCommandOptions {
  std::string sphere;       // --sphere X,Y,Z (base frame, --units).
  double radius_mm = 0.0;   // --radius MM.
  std::string hand_eye;     // --hand-eye V1,...,V6 (--convention, --units).
  std::string from_result;  // --from-result result.json.
  std::string start;        // --start V1,...,V6: a flange pose at which the sensor sees the sphere.
  std::string convention;   // --convention NAME (of --start, --hand-eye and plan.json's poses).
  std::string units = "mm";  // --units mm|m.
  int samples = 30;          // --samples N.
  std::string format;        // --format fanuc|kuka|abb|ur|csv.
  std::string out;           // --out DIR.
  double max_tilt_deg = 40.0;
  double fov_width_mm = 0.0;
  std::string depth;  // --depth MIN,MAX (mm).
  std::string box;    // --box X0,Y0,Z0,X1,Y1,Z1 (--units).
  unsigned seed = 1;
};

void AddPlanOptions(CLI::App* app, PlanCommandOptions* o);

int RunPlanCommand(const PlanCommandOptions& o, std::ostream& out);

}  // namespace spherecal
