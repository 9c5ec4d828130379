// SPDX-License-Identifier: Apache-2.0
// Weighted affine registration by Gauss-Newton with line search (the M-step of
// Eq. 10, and the fixed-support motion re-estimation of Sect. 3.3).
//
// It finds the affine M minimising sum_x w(x) rho(I_0(x) - I_f(M(x))) over the
// pixels of the reference image that carry weight, where rho is a Huber loss so that
// occluded pixels do not drag the motion.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "core/geometry.h"
#include "kernels/warp_kernels.h"

namespace mn::acquire {

/// A float image with its spatial gradients, for warping and Gauss-Newton.
struct GradImage {
  cv::Mat image;  // CV_32F
  cv::Mat gx;     // CV_32F, d/dx
  cv::Mat gy;     // CV_32F, d/dy
  int width() const { return image.cols; }
  int height() const { return image.rows; }
};

/// Gradients of a float image (Sobel 3x3, scaled to a per-pixel derivative): what
/// cv::Sobel (3x3, scale 1/8, BORDER_REPLICATE) gives in x and in y, bit for bit, from
/// kernels::sobel_pair (one pass, without OpenCV's per-call set-up; most calls are on
/// small crops of a frame). A view into a larger image is filtered as an image of its
/// own, its edges replicated (cv::Sobel would read the parent past them).
GradImage make_grad_image(const cv::Mat& image32f);

/// `levels` float images (CV_8UC1 -> CV_32F, CV_8UC3 -> CV_32FC3), level 0 = the input,
/// each next one pyrDown'ed.
std::vector<cv::Mat> float_pyramid(const cv::Mat& image8u, int levels);
/// The same of an 8-bit gray image, with gradients.
std::vector<GradImage> grad_pyramid(const cv::Mat& gray8u, int levels);

/// The views the kernels read: a CV_32F image as a plane, an affine in float.
kernels::PlaneF plane_of(const cv::Mat& image32f);
kernels::AffineF affine_f(const Affine2& m);

/// A motion of level-0 coordinates expressed at pyramid level `level` (pyrDown maps a
/// pixel centre x to (x + 0.5) / 2 - 0.5), and back.
Affine2 affine_to_level(const Affine2& m, int level);
Affine2 affine_from_level(const Affine2& m, int level);

/// Bilinear sample of a single-channel image of T (float or 8-bit) at (x, y); false
/// outside [0, w-1] x [0, h-1].
template <typename T>
inline bool sample_bilinear_as(const cv::Mat& img, double x, double y, float* out) {
  if (!(x >= 0.0 && y >= 0.0 && x <= img.cols - 1 && y <= img.rows - 1)) return false;
  int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  if (x0 >= img.cols - 1) x0 = img.cols - 2;
  if (y0 >= img.rows - 1) y0 = img.rows - 2;
  if (x0 < 0 || y0 < 0) {  // a 1-pixel-wide image
    *out = static_cast<float>(img.at<T>(0, 0));
    return true;
  }
  const float fx = static_cast<float>(x - x0), fy = static_cast<float>(y - y0);
  const T* r0 = img.ptr<T>(y0) + x0;
  const T* r1 = img.ptr<T>(y0 + 1) + x0;
  *out = (1 - fy) * ((1 - fx) * r0[0] + fx * r0[1]) + fy * ((1 - fx) * r1[0] + fx * r1[1]);
  return true;
}

/// Bilinear sample of a CV_32F image.
inline bool sample_bilinear(const cv::Mat& img, double x, double y, float* out) {
  return sample_bilinear_as<float>(img, x, y, out);
}

/// A reference pixel that takes part in a registration, with its weight.
struct WeightedPixel {
  float x, y;    // reference-image coordinates
  float value;   // I_0(x, y)
  float weight;  // e.g. the layer assignment lambda_i(x)
};

/// The motion a registration may find. A similarity (rotation, uniform scale and
/// translation) is what a limb turning in the image plane does; its 4 parameters stay
/// well defined on a long, plain sleeve whose outline pins down neither the shear nor
/// the stretch along it, which a 6-parameter affine fit then takes from the noise.
/// kPinnedSimilarity is a similarity that holds RegistrationOptions::pin where `init`
/// puts it: rotation and scale about a joint whose place the parent link gives (2
/// parameters). A limb held at its shoulder cannot slide along its own plain sleeve.
enum class MotionModel { kAffine, kSimilarity, kPinnedSimilarity };

struct RegistrationOptions {
  MotionModel model = MotionModel::kAffine;
  int iterations = 8;      // Gauss-Newton steps
  double huber_px = 6.0;   // residual (gray levels) beyond which the loss grows linearly
  double min_step = 1e-4;  // stop when the largest displacement change (px) over the support is below this
  double damping = 1e-6;   // Levenberg term, relative to the Hessian's diagonal
  Vec2 pin;                // kPinnedSimilarity: the reference point held fixed (support coordinates)
};

struct RegistrationResult {
  Affine2 motion;
  double cost = 0.0;    // weighted mean robust cost at the end
  double rms = 0.0;     // weighted RMS residual of the pixels that stayed inside `frame`
  double inside = 0.0;  // weight fraction of the support that landed inside `frame` (which may be a crop)
  int iterations = 0;
};

/// The same pixels as parallel arrays, the layout the kernels read; kept across calls
/// so that refilling them does not allocate.
struct PixelArrays {
  std::vector<float> x, y, value, weight;
  void clear() {
    x.clear();
    y.clear();
    value.clear();
    weight.clear();
  }
  void push(float px, float py, float v, float w) {
    x.push_back(px);
    y.push_back(py);
    value.push_back(v);
    weight.push_back(w);
  }
  std::size_t size() const { return x.size(); }
  kernels::Support view() const { return {x.data(), y.data(), value.data(), weight.data(), x.size()}; }
};

/// Registers the weighted reference pixels into `frame` starting from `init` (with
/// MotionModel::kSimilarity, from init's nearest similarity; with kPinnedSimilarity,
/// from that similarity moved so that it carries the pin to init's image of it, which
/// every step then keeps).
RegistrationResult register_affine(const kernels::Support& pixels, const GradImage& frame, const Affine2& init,
                                   const RegistrationOptions& options);
RegistrationResult register_affine(const std::vector<WeightedPixel>& pixels, const GradImage& frame,
                                   const Affine2& init, const RegistrationOptions& options);

}  // namespace mn::acquire
