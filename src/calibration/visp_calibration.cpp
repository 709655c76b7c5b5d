// ViSP's own camera model of the grid nodes (vpCalibration) and its camera file (vpXmlParserCamera),
// so that ViSP users can take the calibration into their visual-servoing code.
#include "ceiling_lamp_nav/calibration/grid_calibration.h"

#include <visp3/core/vpCameraParameters.h>
#include <visp3/core/vpException.h>
#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpImagePoint.h>
#include <visp3/core/vpXmlParserCamera.h>
#include <visp3/vision/vpCalibration.h>

#include <cmath>
#include <stdexcept>

namespace ceiling_lamp_nav
{

VispCameraFit fitVispCamera(const GridCalibration& calibration, const GridSpec& spec)
{
  VispCameraFit fit;
  const CameraModel& lens = calibration.plumb_bob;
  // One image, the one with most nodes: with several fronto-parallel views the free per-view
  // distance lets vpCalibration's virtual visual servoing run off along the f/Z gauge.
  size_t best = 0;
  for (size_t i = 1; i < calibration.detections.size(); ++i)
    if (calibration.detections[i].foundCount() > calibration.detections[best].foundCount())
      best = i;
  std::vector<vpCalibration> table;
  for (size_t i = best; i == best && i < calibration.detections.size() && i < calibration.poses.size(); ++i)
  {
    vpCalibration cal;
    cal.init();
    for (const GridNode& n : calibration.detections[i].nodes)
      if (n.found)
      {
        vpImagePoint ip(n.measured.y, n.measured.x);  // (i, j) = (v, u)
        cal.addPoint((n.col - 0.5 * (spec.cols - 1)) * spec.spacing, (n.row - 0.5 * (spec.rows - 1)) * spec.spacing,
                     0.0, ip);
      }
    const BoardPose& pose = calibration.poses[i];
    cal.cMo.buildFrom(pose.x, pose.y, spec.distance, 0.0, 0.0, pose.yaw);
    cal.cMo_dist = cal.cMo;
    table.push_back(cal);
  }
  try
  {
    vpCameraParameters cam;
    cam.initPersProjWithDistortion(lens.fx, lens.fy, lens.cx, lens.cy, 0.0, 0.0);
    for (vpCalibration& cal : table)
    {
      cal.cam = cam;
      cal.cam_dist = cam;
    }
    double rms = 0.0;
    vpCalibration::computeCalibrationMulti(vpCalibration::CALIB_VIRTUAL_VS_DIST, table, cam, rms, false);
    // Back to the grid's gauge: vpCalibration cannot hold Z, and a fronto-parallel plane fixes only
    // px / Z. Scaling Z by s scales px by s and the normalized radius by 1/s, so kud, kdu by s^2;
    // the model's pixels are unchanged.
    const double s = cam.get_px() / lens.fx;
    fit.px = cam.get_px() / s;
    fit.py = cam.get_py() / s;
    fit.u0 = cam.get_u0();
    fit.v0 = cam.get_v0();
    fit.kud = cam.get_kud() / (s * s);
    fit.kdu = cam.get_kdu() / (s * s);
    fit.rms = rms;
    if (!(s > 0.0) || !std::isfinite(fit.px) || !std::isfinite(fit.kud))
      fit.problem = "vpCalibration did not converge";
  }
  catch (const vpException& e)
  {
    fit.problem = std::string("vpCalibration: ") + e.what();
  }
  return fit;
}

void saveVispCameraXml(const VispCameraFit& fit, int width, int height, const std::string& camera_name,
                       const std::string& path)
{
  if (!fit.problem.empty())
    throw std::runtime_error(path + ": no ViSP model to write (" + fit.problem + ")");
  vpCameraParameters without, with;
  without.initPersProjWithoutDistortion(fit.px, fit.py, fit.u0, fit.v0);
  with.initPersProjWithDistortion(fit.px, fit.py, fit.u0, fit.v0, fit.kud, fit.kdu);
  vpXmlParserCamera xml;
  const unsigned w = static_cast<unsigned>(width), h = static_cast<unsigned>(height);
  if (xml.save(without, path, camera_name, w, h, "calibrate_grid: ViSP model of the grid nodes") !=
          vpXmlParserCamera::SEQUENCE_OK ||
      xml.save(with, path, camera_name, w, h) != vpXmlParserCamera::SEQUENCE_OK)
    throw std::runtime_error(path + ": vpXmlParserCamera could not write the camera file");
}

}  // namespace ceiling_lamp_nav
