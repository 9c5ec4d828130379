// SPDX-License-Identifier: Apache-2.0
// MJPEG decoding: known pictures encoded here with TurboJPEG (quality 95, the
// subsamplings cameras send) decode to within JPEG's error of the original, gray is
// exactly convert_frame's formula on the decoded RGB, and every refusal (truncated,
// garbage, wrong size, no data, bad views) returns its status and leaves both planes
// untouched. Also the stream quirks of real UVC cameras: no Huffman tables (the
// standard ones are meant), zero padding after EOI, stray bytes before EOI.
#include "core/mjpeg.h"

#include <gtest/gtest.h>
#include <turbojpeg.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <random>
#include <string>
#include <utility>
#include <vector>

namespace mn {
namespace {

using Bytes = std::vector<std::uint8_t>;

/// A picture JPEG keeps well, like a camera's: smooth colour ramps, a few hard-edged
/// blocks (where chroma subsampling bites) and mild noise.
Bytes TestPicture(int w, int h) {
  Bytes rgb(static_cast<std::size_t>(w) * h * 3);
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> noise(-3, 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      std::uint8_t* p = &rgb[(static_cast<std::size_t>(y) * w + x) * 3];
      int r = 40 + 170 * x / w, g = 30 + 190 * y / h, b = 128 + static_cast<int>(60 * std::sin(0.05 * (x + y)));
      if ((x / 24 + y / 24) % 5 == 0) r = 220, g = 60, b = 40;  // saturated blocks
      const int n = noise(rng);
      p[0] = static_cast<std::uint8_t>(std::clamp(r + n, 0, 255));
      p[1] = static_cast<std::uint8_t>(std::clamp(g + n, 0, 255));
      p[2] = static_cast<std::uint8_t>(std::clamp(b + n, 0, 255));
    }
  return rgb;
}

Bytes Encode(const Bytes& rgb, int w, int h, int subsamp, int quality = 95) {
  tjhandle tj = tjInitCompress();
  EXPECT_NE(tj, nullptr);
  unsigned char* buf = nullptr;
  unsigned long size = 0;
  const int rc = tjCompress2(tj, rgb.data(), w, 3 * w, h, TJPF_RGB, &buf, &size, subsamp, quality, 0);
  EXPECT_EQ(rc, 0) << tjGetErrorStr2(tj);
  Bytes out(buf, buf + size);
  tjFree(buf);
  tjDestroy(tj);
  return out;
}

/// Output planes with padded rows (strides larger than a row) filled with a sentinel,
/// so that a test sees both stray writes and writes on failure.
struct Planes {
  static constexpr std::uint8_t kFill = 0xA5;
  int w, h;
  std::ptrdiff_t gstride, cstride;
  Bytes gray, rgb;
  Planes(int width, int height)
      : w(width),
        h(height),
        gstride(width + 5),
        cstride(3 * width + 7),
        gray(static_cast<std::size_t>(gstride) * height, kFill),
        rgb(static_cast<std::size_t>(cstride) * height, kFill) {}
  GrayView g() { return GrayView(gray.data(), w, h, 1, gstride); }
  RgbView c() { return RgbView(rgb.data(), w, h, 3, cstride); }
  bool untouched() const {
    for (std::uint8_t v : gray)
      if (v != kFill) return false;
    for (std::uint8_t v : rgb)
      if (v != kFill) return false;
    return true;
  }
  std::uint8_t gray_at(int x, int y) const { return gray[static_cast<std::size_t>(y) * gstride + x]; }
  const std::uint8_t* rgb_at(int x, int y) const { return &rgb[static_cast<std::size_t>(y) * cstride + 3 * x]; }
};

struct Case {
  int subsamp;
  const char* name;
  int w, h;
};

class MjpegDecode : public ::testing::TestWithParam<Case> {};

// Sizes that are not multiples of the MCU (16x8 for 4:2:2, 16x16 for 4:2:0) exercise the
// partial blocks on the right and bottom edges.
INSTANTIATE_TEST_SUITE_P(Subsampling, MjpegDecode,
                         ::testing::Values(Case{TJSAMP_422, "422_640x480", 640, 480},
                                           Case{TJSAMP_420, "420_640x480", 640, 480},
                                           Case{TJSAMP_422, "422_150x98", 150, 98},
                                           Case{TJSAMP_420, "420_151x99", 151, 99}),
                         [](const auto& p) { return std::string(p.param.name); });

TEST_P(MjpegDecode, GrayIsTheRgb24FormulaAndRgbIsCloseToTheOriginal) {
  const Case c = GetParam();
  const Bytes original = TestPicture(c.w, c.h);
  const Bytes jpeg = Encode(original, c.w, c.h, c.subsamp);
  MjpegDecoder dec;
  Planes out(c.w, c.h);
  std::string why;
  ASSERT_EQ(dec.decode(jpeg.data(), jpeg.size(), out.g(), out.c(), &why), Status::kOk) << why;
  // JPEG's error, measured as cameras' pictures are judged: the RGB's PSNR, and the
  // luma (what tracking reads) on its own, which 4:2:2 and 4:2:0 keep at full resolution.
  double sq_err = 0, luma_err = 0;
  int luma_max = 0;
  for (int y = 0; y < c.h; ++y)
    for (int x = 0; x < c.w; ++x) {
      const std::uint8_t* p = out.rgb_at(x, y);
      ASSERT_EQ(out.gray_at(x, y), (77 * p[0] + 150 * p[1] + 29 * p[2] + 128) >> 8) << x << "," << y;
      const std::uint8_t* o = &original[(static_cast<std::size_t>(y) * c.w + x) * 3];
      for (int k = 0; k < 3; ++k) sq_err += (p[k] - o[k]) * (p[k] - o[k]);
      const int e = std::abs(out.gray_at(x, y) - ((77 * o[0] + 150 * o[1] + 29 * o[2] + 128) >> 8));
      luma_err += e;
      luma_max = std::max(luma_max, e);
    }
  const double psnr = 10 * std::log10(255.0 * 255.0 / (sq_err / (3.0 * c.w * c.h)));
  EXPECT_GT(psnr, 30.0);
  EXPECT_LT(luma_err / (c.w * c.h), 2.0);
  EXPECT_LE(luma_max, 12);
  // The row padding is never written.
  for (int y = 0; y < c.h; ++y) {
    for (std::ptrdiff_t x = c.w; x < out.gstride; ++x)
      EXPECT_EQ(out.gray[static_cast<std::size_t>(y) * out.gstride + x], Planes::kFill);
    for (std::ptrdiff_t x = 3 * c.w; x < out.cstride; ++x)
      EXPECT_EQ(out.rgb[static_cast<std::size_t>(y) * out.cstride + x], Planes::kFill);
  }
}

TEST_P(MjpegDecode, GrayOnlyMatchesGrayWithRgb) {
  const Case c = GetParam();
  const Bytes jpeg = Encode(TestPicture(c.w, c.h), c.w, c.h, c.subsamp);
  MjpegDecoder dec;
  Planes both(c.w, c.h), gray_only(c.w, c.h);
  ASSERT_EQ(dec.decode(jpeg.data(), jpeg.size(), both.g(), both.c(), nullptr), Status::kOk);
  ASSERT_EQ(dec.decode(jpeg.data(), jpeg.size(), gray_only.g(), RgbView(), nullptr), Status::kOk);
  EXPECT_EQ(gray_only.gray, both.gray);
  for (std::uint8_t v : gray_only.rgb) ASSERT_EQ(v, Planes::kFill);
}

TEST(Mjpeg, DecoderIsReusedAcrossFramesAndSizes) {
  MjpegDecoder dec;
  const Bytes a = Encode(TestPicture(64, 48), 64, 48, TJSAMP_420);
  Bytes pic_b = TestPicture(64, 48);
  for (auto& v : pic_b) v = static_cast<std::uint8_t>(255 - v);
  const Bytes b = Encode(pic_b, 64, 48, TJSAMP_422);
  const Bytes big = Encode(TestPicture(96, 80), 96, 80, TJSAMP_422);
  Planes first(64, 48), second(64, 48), fresh(64, 48), large(96, 80);
  ASSERT_EQ(dec.decode(a.data(), a.size(), first.g(), first.c(), nullptr), Status::kOk);
  ASSERT_EQ(dec.decode(big.data(), big.size(), large.g(), large.c(), nullptr), Status::kOk);
  ASSERT_EQ(dec.decode(b.data(), b.size(), second.g(), second.c(), nullptr), Status::kOk);
  MjpegDecoder other;
  ASSERT_EQ(other.decode(b.data(), b.size(), fresh.g(), fresh.c(), nullptr), Status::kOk);
  EXPECT_EQ(second.gray, fresh.gray);
  EXPECT_EQ(second.rgb, fresh.rgb);
  EXPECT_NE(first.gray, second.gray);
  MjpegDecoder moved(std::move(dec));
  Planes again(64, 48);
  ASSERT_EQ(moved.decode(b.data(), b.size(), again.g(), again.c(), nullptr), Status::kOk);
  EXPECT_EQ(again.rgb, fresh.rgb);
}

TEST(Mjpeg, GrayscaleJpegGivesEqualChannels) {
  const Bytes jpeg = Encode(TestPicture(80, 60), 80, 60, TJSAMP_GRAY);
  MjpegDecoder dec;
  Planes out(80, 60);
  ASSERT_EQ(dec.decode(jpeg.data(), jpeg.size(), out.g(), out.c(), nullptr), Status::kOk);
  for (int y = 0; y < 60; ++y)
    for (int x = 0; x < 80; ++x) {
      const std::uint8_t* p = out.rgb_at(x, y);
      ASSERT_EQ(p[0], p[1]);
      ASSERT_EQ(p[1], p[2]);
      ASSERT_EQ(out.gray_at(x, y), p[0]);
    }
}

// The refusals. Each one must leave both planes as they were.
class MjpegRefuses : public ::testing::Test {
 protected:
  void SetUp() override { jpeg = Encode(TestPicture(kW, kH), kW, kH, TJSAMP_422); }
  Status Decode(const Bytes& data, std::string* why = nullptr) {
    return dec.decode(data.empty() ? nullptr : data.data(), data.size(), out.g(), out.c(), why);
  }
  static constexpr int kW = 160, kH = 120;
  Bytes jpeg;
  MjpegDecoder dec;
  Planes out{kW, kH};
};

TEST_F(MjpegRefuses, HalfAFrameAsTruncated) {
  const Bytes half(jpeg.begin(), jpeg.begin() + static_cast<std::ptrdiff_t>(jpeg.size() / 2));
  std::string why;
  EXPECT_EQ(Decode(half, &why), Status::kTruncatedFrame);
  EXPECT_NE(why.find("ends early"), std::string::npos) << why;
  EXPECT_TRUE(out.untouched());
}

TEST_F(MjpegRefuses, AFrameCutInsideItsHeaderAsTruncated) {
  const Bytes head(jpeg.begin(), jpeg.begin() + 40);
  EXPECT_EQ(Decode(head), Status::kTruncatedFrame);
  EXPECT_TRUE(out.untouched());
}

TEST_F(MjpegRefuses, AScanCutShortBeforeItsEoiAsTruncated) {
  // The transfer lost the end of the scan but the EOI marker arrived: libjpeg's
  // "premature end of data segment".
  Bytes cut(jpeg.begin(), jpeg.begin() + static_cast<std::ptrdiff_t>(jpeg.size() / 2));
  cut.push_back(0xFF);
  cut.push_back(0xD9);
  std::string why;
  EXPECT_EQ(Decode(cut, &why), Status::kTruncatedFrame) << why;
  EXPECT_NE(why.find("libjpeg"), std::string::npos) << why;
  EXPECT_TRUE(out.untouched());
}

TEST_F(MjpegRefuses, GarbageAsCorrupt) {
  std::mt19937 rng(3);
  Bytes garbage(5000);
  for (auto& v : garbage) v = static_cast<std::uint8_t>(rng());
  garbage[0] = 0x12;  // whatever the generator gave, not an SOI marker
  std::string why;
  EXPECT_EQ(Decode(garbage, &why), Status::kCorruptData);
  EXPECT_NE(why.find("not a JPEG"), std::string::npos) << why;
  EXPECT_TRUE(out.untouched());
  // Framed like a JPEG (SOI ... EOI) with noise between: still not one.
  garbage[0] = 0xFF, garbage[1] = 0xD8, garbage[garbage.size() - 2] = 0xFF, garbage.back() = 0xD9;
  EXPECT_EQ(Decode(garbage, &why), Status::kCorruptData) << why;
  EXPECT_TRUE(out.untouched());
  // And with no marker at all between SOI and EOI (libjpeg skips such bytes looking
  // for one, and TurboJPEG reports an image of 0x0).
  std::fill(garbage.begin() + 2, garbage.end() - 2, std::uint8_t{0x33});
  EXPECT_EQ(Decode(garbage, &why), Status::kCorruptData) << why;
  EXPECT_NE(why.find("no image"), std::string::npos) << why;
  EXPECT_TRUE(out.untouched());
}

/// Where each marker segment before the scan starts: {offset, marker}.
std::vector<std::pair<std::size_t, std::uint8_t>> Segments(const Bytes& jpeg) {
  std::vector<std::pair<std::size_t, std::uint8_t>> out;
  std::size_t i = 2;
  while (i + 4 <= jpeg.size() && jpeg[i] == 0xFF) {
    out.emplace_back(i, jpeg[i + 1]);
    if (jpeg[i + 1] == 0xDA) break;
    i += 2 + ((static_cast<std::size_t>(jpeg[i + 2]) << 8) | jpeg[i + 3]);
  }
  return out;
}

TEST_F(MjpegRefuses, DamagedHeadersAsCorrupt) {
  // Stray bytes between two header segments: a warning libjpeg recovers from, but
  // one that says the frame is not what the camera meant.
  const auto segs = Segments(jpeg);
  ASSERT_GE(segs.size(), 3u);
  Bytes junk = jpeg;
  junk.insert(junk.begin() + static_cast<std::ptrdiff_t>(segs[2].first), {0x12, 0x34, 0x56});
  std::string why;
  EXPECT_EQ(Decode(junk, &why), Status::kCorruptData) << why;
  EXPECT_NE(why.find("extraneous bytes"), std::string::npos) << why;
  EXPECT_TRUE(out.untouched());
  // A frame header (SOF0) whose first component uses a quantisation table never defined.
  Bytes bad = jpeg;
  std::size_t sof = 0;
  for (const auto& [at, marker] : segs)
    if (marker == 0xC0) sof = at;
  ASSERT_NE(sof, 0u);
  bad[sof + 12] = 3;  // FF C0, length (2), precision, height (2), width (2), count, id, sampling, table
  EXPECT_EQ(Decode(bad, &why), Status::kCorruptData) << why;
  EXPECT_NE(why.find("libjpeg"), std::string::npos) << why;
  EXPECT_TRUE(out.untouched());
}

TEST_F(MjpegRefuses, AnotherSizeWithBothSizesNamed) {
  MjpegDecoder d;
  Planes wrong(kW + 16, kH);
  std::string why;
  EXPECT_EQ(d.decode(jpeg.data(), jpeg.size(), wrong.g(), wrong.c(), &why), Status::kSizeMismatch);
  EXPECT_NE(why.find("160x120"), std::string::npos) << why;
  EXPECT_NE(why.find("176x120"), std::string::npos) << why;
  EXPECT_TRUE(wrong.untouched());
}

TEST_F(MjpegRefuses, NoDataAndBadViewsAsInvalidArguments) {
  std::string why;
  EXPECT_EQ(dec.decode(jpeg.data(), 0, out.g(), out.c(), &why), Status::kInvalidArgument);
  EXPECT_EQ(dec.decode(nullptr, jpeg.size(), out.g(), out.c(), &why), Status::kInvalidArgument);
  EXPECT_EQ(dec.decode(jpeg.data(), jpeg.size(), GrayView(), out.c(), &why), Status::kInvalidArgument);
  GrayView three = out.g();
  three.channels = 3;
  EXPECT_EQ(dec.decode(jpeg.data(), jpeg.size(), three, out.c(), &why), Status::kInvalidArgument);
  RgbView one = out.c();
  one.channels = 1;
  EXPECT_EQ(dec.decode(jpeg.data(), jpeg.size(), out.g(), one, &why), Status::kInvalidArgument);
  RgbView smaller = out.c();
  smaller.width -= 1;
  EXPECT_EQ(dec.decode(jpeg.data(), jpeg.size(), out.g(), smaller, &why), Status::kInvalidArgument);
  GrayView narrow = out.g();
  narrow.stride_bytes = kW - 1;
  EXPECT_EQ(dec.decode(jpeg.data(), jpeg.size(), narrow, out.c(), &why), Status::kInvalidArgument);
  EXPECT_TRUE(out.untouched());
}

TEST_F(MjpegRefuses, GoodFrameAfterEveryKindOfBadOne) {
  // One decoder sees every kind of bad frame, each followed by a good one, which must
  // decode as on a fresh decoder: no failure may leave the decoder broken.
  Planes ref(kW, kH);
  ASSERT_EQ(MjpegDecoder().decode(jpeg.data(), jpeg.size(), ref.g(), ref.c(), nullptr), Status::kOk);
  std::mt19937 rng(5);
  Bytes noise(3000);
  for (auto& v : noise) v = static_cast<std::uint8_t>(rng());
  noise[0] = 0xFF, noise[1] = 0xD8, noise[noise.size() - 2] = 0xFF, noise.back() = 0xD9;
  Bytes cut(jpeg.begin(), jpeg.begin() + static_cast<std::ptrdiff_t>(jpeg.size() / 2));
  Bytes cut_eoi = cut;
  cut_eoi.push_back(0xFF);
  cut_eoi.push_back(0xD9);
  Bytes junk_header = jpeg;
  junk_header.insert(junk_header.begin() + static_cast<std::ptrdiff_t>(Segments(jpeg)[2].first), {1, 2, 3});
  const Bytes other_size = Encode(TestPicture(kW + 16, kH), kW + 16, kH, TJSAMP_420);
  for (const Bytes* bad : std::vector<const Bytes*>{&noise, &cut, &cut_eoi, &junk_header, &other_size}) {
    ASSERT_NE(Decode(*bad), Status::kOk);
    std::string why;
    ASSERT_EQ(Decode(jpeg, &why), Status::kOk) << why;
    EXPECT_EQ(out.gray, ref.gray);
    EXPECT_EQ(out.rgb, ref.rgb);
  }
}

// Real cameras' streams. A clean frame's decode is the reference for each.
class MjpegCameraQuirks : public MjpegRefuses {
 protected:
  void SetUp() override {
    MjpegRefuses::SetUp();
    ASSERT_EQ(dec.decode(jpeg.data(), jpeg.size(), clean.g(), clean.c(), nullptr), Status::kOk);
  }
  void ExpectDecodesLikeTheCleanFrame(const Bytes& data) {
    std::string why;
    ASSERT_EQ(Decode(data, &why), Status::kOk) << why;
    EXPECT_EQ(out.gray, clean.gray);
    EXPECT_EQ(out.rgb, clean.rgb);
  }
  Planes clean{kW, kH};
};

TEST_F(MjpegCameraQuirks, ZeroPaddingAfterEoi) {
  Bytes padded = jpeg;
  padded.resize(jpeg.size() + 300, 0);
  ExpectDecodesLikeTheCleanFrame(padded);
}

TEST_F(MjpegCameraQuirks, NoHuffmanTablesMeansTheStandardOnes) {
  // UVC MJPEG frames often omit DHT (the AVI1 convention); libjpeg then uses the
  // tables of the JPEG standard's Annex K, which are also what TurboJPEG encodes with.
  Bytes stripped(jpeg.begin(), jpeg.begin() + 2);
  std::size_t i = 2;
  bool dropped = false;
  while (i + 4 <= jpeg.size() && jpeg[i] == 0xFF) {
    const std::uint8_t marker = jpeg[i + 1];
    const std::size_t len = (static_cast<std::size_t>(jpeg[i + 2]) << 8) | jpeg[i + 3];
    if (marker == 0xDA) break;  // start of scan: the rest is copied as is
    if (marker == 0xC4)
      dropped = true;
    else
      stripped.insert(stripped.end(), jpeg.begin() + static_cast<std::ptrdiff_t>(i),
                      jpeg.begin() + static_cast<std::ptrdiff_t>(i + 2 + len));
    i += 2 + len;
  }
  ASSERT_TRUE(dropped);
  stripped.insert(stripped.end(), jpeg.begin() + static_cast<std::ptrdiff_t>(i), jpeg.end());
  ExpectDecodesLikeTheCleanFrame(stripped);
}

TEST_F(MjpegCameraQuirks, StrayBytesBeforeEoi) {
  // libjpeg: "Corrupt JPEG data: 2 extraneous bytes before marker 0xd9", which some
  // webcams cause on every frame; the picture is whole.
  Bytes junk(jpeg.begin(), jpeg.end() - 2);
  junk.push_back(0x12);
  junk.push_back(0x34);
  junk.push_back(0xFF);
  junk.push_back(0xD9);
  ExpectDecodesLikeTheCleanFrame(junk);
}

}  // namespace
}  // namespace mn
