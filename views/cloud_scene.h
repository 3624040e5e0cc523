// The base-frame cloud (core/base_cloud.h) as VTK props: its points, each coloured by its signed
// distance to the cloud's own sphere on a diverging map (SignedDistanceColor: blue inside, grey
// on it, vermillion outside), and a horizontal colour bar in mm. One actor and one bar, kept
// and updated in place (a new cloud adds or removes no prop), for the window's 3D view.
#pragma once

#include <vtkActor.h>
#include <vtkLookupTable.h>
#include <vtkScalarBarActor.h>
#include <vtkSmartPointer.h>

#include "core/base_cloud.h"

class vtkRenderer;

namespace spherecal {

// The colour scale a cloud is drawn at: +-this, mm, the smallest 1, 2, 2.5 or 5 times a power
// of ten at or above the 98th percentile of |signed distance| (at least 0.001 mm); 0.05 mm for
// a cloud without distances (a failed fit).
double CloudScaleFor(const BaseCloud& cloud);

class CloudScene {
 public:
  // Point size in pixels (as spheres) and the bar's font size in pixels.
  explicit CloudScene(double point_size_px = 3.0, int font_px = 14);
  // Draws `cloud`'s points at the colour scale +-scale_mm (> 0). A cloud whose fit failed is
  // drawn in the grey of 0.
  void Update(const BaseCloud& cloud, double scale_mm);
  // Draws nothing (no points; the bar keeps its scale).
  void Clear();
  // Adds the points to `points_renderer` and the bar to `bar_renderer` (either may be null).
  void AddTo(vtkRenderer* points_renderer, vtkRenderer* bar_renderer) const;
  vtkActor* points() const { return points_; }
  vtkScalarBarActor* bar() const { return bar_; }
  vtkLookupTable* lookup_table() const { return lut_; }
  double scale_mm() const { return scale_mm_; }
  long point_count() const;

 private:
  vtkSmartPointer<vtkActor> points_;
  vtkSmartPointer<vtkLookupTable> lut_;
  vtkSmartPointer<vtkScalarBarActor> bar_;
  double scale_mm_ = 0.0;
};

}  // namespace spherecal
