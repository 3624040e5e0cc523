#include "views/cloud_scene.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <vtkCellArray.h>
#include <vtkDoubleArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>
#include <vtkTextProperty.h>

#include "views/style.h"

namespace spherecal {
namespace {

// Smallest 1, 2, 2.5 or 5 times a power of ten not below v (v > 0).
double NiceCeil(double v) {
  const double p = std::pow(10.0, std::floor(std::log10(v)));
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0}) {
    if (m * p >= v * (1 - 1e-9)) return m * p;
  }
  return 10 * p;
}

// Five labels, -max to +max, with the decimals the half step needs.
void SetLabels(vtkScalarBarActor* bar, double max_mm) {
  const double step = max_mm / 2;
  int decimals = 0;
  while (decimals < 6 && std::abs(std::round(step * std::pow(10.0, decimals)) -
                                  step * std::pow(10.0, decimals)) > 1e-6) {
    ++decimals;
  }
  bar->SetNumberOfLabels(5);
  bar->SetLabelFormat(Format("%%+.%df", decimals).c_str());
}

}  // namespace

double CloudScaleFor(const BaseCloud& cloud) {
  if (cloud.signed_distance_mm.empty()) return 0.05;
  std::vector<double> a;
  a.reserve(cloud.signed_distance_mm.size());
  for (double d : cloud.signed_distance_mm) a.push_back(std::abs(d));
  const size_t k = static_cast<size_t>(0.98 * static_cast<double>(a.size() - 1));
  std::nth_element(a.begin(), a.begin() + static_cast<long>(k), a.end());
  return NiceCeil(std::max(a[k], 0.001));
}

CloudScene::CloudScene(double point_size_px, int font_px) {
  lut_ = vtkSmartPointer<vtkLookupTable>::New();
  lut_->SetNumberOfTableValues(256);
  for (int k = 0; k < 256; ++k) {
    const Rgb c = SignedDistanceColor(2.0 * k / 255.0 - 1.0, 1.0);
    lut_->SetTableValue(k, c[0], c[1], c[2], 1.0);
  }
  lut_->SetRange(-1.0, 1.0);
  lut_->Build();
  vtkNew<vtkPolyDataMapper> mapper;
  vtkNew<vtkPolyData> empty;
  mapper->SetInputData(empty);
  mapper->SetScalarModeToUsePointData();
  mapper->UseLookupTableScalarRangeOn();
  mapper->ScalarVisibilityOn();
  mapper->SetLookupTable(lut_);
  points_ = vtkSmartPointer<vtkActor>::New();
  points_->SetMapper(mapper);
  points_->GetProperty()->SetRenderPointsAsSpheres(true);
  points_->GetProperty()->SetPointSize(static_cast<float>(point_size_px));
  bar_ = vtkSmartPointer<vtkScalarBarActor>::New();
  bar_->SetLookupTable(lut_);
  bar_->SetTitle(DisplayText("cloud: distance to its sphere ‖x − c‖ − R (mm)").c_str());
  bar_->SetOrientationToHorizontal();
  bar_->SetTextPositionToSucceedScalarBar();
  bar_->UnconstrainedFontSizeOn();
  ApplyFont(bar_->GetTitleTextProperty(), FontFace::kSans, font_px);
  ApplyFont(bar_->GetLabelTextProperty(), FontFace::kSans, font_px);
  // Where the residual bar is (views/scene.cc): the window shows one or the other.
  bar_->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
  bar_->SetPosition(0.58, 0.03);
  bar_->SetPosition2(0.36, 0.13);
  bar_->SetBarRatio(0.25);
  SetLabels(bar_, 1.0);
}

void CloudScene::Update(const BaseCloud& cloud, double scale_mm) {
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  vtkNew<vtkCellArray> verts;
  vtkNew<vtkDoubleArray> distance;
  distance->SetName("signed_distance_mm");
  const bool has = cloud.signed_distance_mm.size() == cloud.points.size();
  for (size_t k = 0; k < cloud.points.size(); ++k) {
    const vtkIdType id = points->InsertNextPoint(cloud.points[k].data());
    verts->InsertNextCell(1, &id);
    distance->InsertNextValue(has ? cloud.signed_distance_mm[k] : 0.0);
  }
  vtkNew<vtkPolyData> data;
  data->SetPoints(points);
  data->SetVerts(verts);
  data->GetPointData()->SetScalars(distance);
  vtkPolyDataMapper::SafeDownCast(points_->GetMapper())->SetInputData(data);
  if (scale_mm > 0 && scale_mm != scale_mm_) {
    scale_mm_ = scale_mm;
    lut_->SetRange(-scale_mm, scale_mm);
    SetLabels(bar_, scale_mm);
  }
}

void CloudScene::Clear() {
  vtkNew<vtkPolyData> empty;
  vtkPolyDataMapper::SafeDownCast(points_->GetMapper())->SetInputData(empty);
}

void CloudScene::AddTo(vtkRenderer* points_renderer, vtkRenderer* bar_renderer) const {
  if (points_renderer != nullptr) points_renderer->AddActor(points_);
  if (bar_renderer != nullptr) bar_renderer->AddViewProp(bar_);
}

long CloudScene::point_count() const {
  auto* data = vtkPolyData::SafeDownCast(points_->GetMapper()->GetInputDataObject(0, 0));
  return data == nullptr ? 0 : static_cast<long>(data->GetNumberOfPoints());
}

}  // namespace spherecal
