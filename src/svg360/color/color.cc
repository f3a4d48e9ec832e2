#include "svg360/color/color.h"

#include <lcms2.h>

#include <cmath>
#include <cstdio>
#include <mutex>

#include "svg360/util/error.h"

namespace svg360 {

namespace {

// One pair of lcms2 transforms for the whole process. cmsFLAGS_NOCACHE makes cmsDoTransform
// safe to call from several threads at once.
struct Transforms {
  cmsHTRANSFORM to_lab = nullptr;
  cmsHTRANSFORM to_rgb = nullptr;
  Transforms() {
    cmsHPROFILE srgb = cmsCreate_sRGBProfile();
    cmsHPROFILE lab = cmsCreateLab4Profile(nullptr);
    to_lab = cmsCreateTransform(srgb, TYPE_RGB_8, lab, TYPE_Lab_DBL, INTENT_PERCEPTUAL,
                                cmsFLAGS_NOCACHE);
    to_rgb = cmsCreateTransform(lab, TYPE_Lab_DBL, srgb, TYPE_RGB_8, INTENT_PERCEPTUAL,
                                cmsFLAGS_NOCACHE);
    cmsCloseProfile(srgb);
    cmsCloseProfile(lab);
    CheckInvariant(to_lab && to_rgb, "lcms2 could not create the sRGB/Lab transforms");
  }
};

const Transforms& GetTransforms() {
  static const Transforms transforms;
  return transforms;
}

}  // namespace

std::string ToHex(Rgb color) {
  char buffer[8];
  std::snprintf(buffer, sizeof buffer, "#%02x%02x%02x", color.r, color.g, color.b);
  return buffer;
}

Lab ToLab(Rgb color) {
  const uint8_t in[3] = {color.r, color.g, color.b};
  cmsCIELab out;
  cmsDoTransform(GetTransforms().to_lab, in, &out, 1);
  return {out.L, out.a, out.b};
}

std::vector<Lab> ToLab(const std::vector<Rgb>& colors) {
  static_assert(sizeof(Rgb) == 3, "Rgb must be packed as 3 bytes");
  std::vector<cmsCIELab> lab(colors.size());
  if (!colors.empty()) {
    cmsDoTransform(GetTransforms().to_lab, colors.data(), lab.data(),
                   static_cast<cmsUInt32Number>(colors.size()));
  }
  std::vector<Lab> out(colors.size());
  for (size_t i = 0; i < colors.size(); ++i) out[i] = {lab[i].L, lab[i].a, lab[i].b};
  return out;
}

Rgb ToRgb(const Lab& lab) {
  const cmsCIELab in{lab.L, lab.a, lab.b};
  uint8_t out[3];
  cmsDoTransform(GetTransforms().to_rgb, &in, out, 1);
  return {out[0], out[1], out[2]};
}

double DeltaE2000(const Lab& a, const Lab& b) {
  const cmsCIELab la{a.L, a.a, a.b}, lb{b.L, b.a, b.b};
  return cmsCIE2000DeltaE(&la, &lb, 1.0, 1.0, 1.0);
}

double DeltaE2000(Rgb a, Rgb b) { return DeltaE2000(ToLab(a), ToLab(b)); }

double MeanDeltaE2000(const std::vector<Rgb>& a, const std::vector<Rgb>& b) {
  if (a.empty()) return 0.0;
  const std::vector<Lab> la = ToLab(a), lb = ToLab(b);
  double sum = 0;
  for (size_t i = 0; i < la.size(); ++i) sum += DeltaE2000(la[i], lb[i]);
  return sum / double(la.size());
}

}  // namespace svg360
