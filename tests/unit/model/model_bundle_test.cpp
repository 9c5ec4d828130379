// SPDX-License-Identifier: Apache-2.0
// model.json with its link textures: an exact round trip of every RGBA byte (alpha 0
// pixels included), other PNG types converted to RGBA, every refusal of a bad model or
// sidecar with the file named and nothing loaded, and saves that fail part-way without
// ever leaving a model that names a missing texture.
#include "model/model_bundle.h"

#include <gtest/gtest.h>
#include <png.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <set>

#include "core/file_io.h"
#include "model/model_io.h"

namespace mn {
namespace {

namespace fs = std::filesystem;

/// Three links in a chain, ids not equal to their index (0, 3, 7), so that names made
/// from ids are told apart from names made from positions.
Model ChainModel() {
  Model m;
  m.width = 160;
  m.height = 120;
  m.reference_frame = 4;
  m.links.push_back({0, -1, {0, 0, 160, 120}, {80, 60}, 19200, "link0.png"});
  m.links.push_back({3, 0, {40, 30, 33, 21}, {56.5, 40.5}, 600, "link3.png"});
  m.links.push_back({7, 3, {70, 40, 17, 9}, {78, 44}, 120, ""});  // saved as link7.png
  m.joints.push_back({0, 3, {45.0, 35.0}, 0.9, 0.2});
  m.joints.push_back({3, 7, {72.0, 44.0}, 0.8, 0.3});
  return m;
}

/// Random RGBA of every link's box size: any byte value in every channel, so alpha 0
/// and 255 both occur with arbitrary colour under them (what a codec that premultiplies
/// or drops hidden colour would get wrong).
std::vector<cv::Mat> RandomTextures(const Model& m, unsigned seed = 1) {
  std::mt19937 rng(seed);
  std::vector<cv::Mat> out;
  for (const auto& l : m.links) {
    cv::Mat t(l.bbox.h, l.bbox.w, CV_8UC4);
    for (int y = 0; y < t.rows; ++y)
      for (int x = 0; x < t.cols * 4; ++x) t.ptr<std::uint8_t>(y)[x] = static_cast<std::uint8_t>(rng());
    for (int x = 0; x < t.cols; ++x) {
      t.ptr<std::uint8_t>(0)[4 * x + 3] = 0;  // a row of fully transparent pixels
      t.ptr<std::uint8_t>(t.rows - 1)[4 * x + 3] = 255;
    }
    out.push_back(t);
  }
  return out;
}

bool SameBytes(const cv::Mat& a, const cv::Mat& b) {
  if (a.type() != b.type() || a.size() != b.size()) return false;
  for (int y = 0; y < a.rows; ++y)
    if (std::memcmp(a.ptr(y), b.ptr(y), a.cols * a.elemSize()) != 0) return false;
  return true;
}

std::vector<std::uint8_t> EncodePng(const cv::Mat& pixels, png_uint_32 format) {
  png_image img{};
  img.version = PNG_IMAGE_VERSION;
  img.width = static_cast<png_uint_32>(pixels.cols);
  img.height = static_cast<png_uint_32>(pixels.rows);
  img.format = format;
  png_alloc_size_t size = 0;
  EXPECT_TRUE(png_image_write_get_memory_size(img, size, 0, pixels.data, 0, nullptr)) << img.message;
  std::vector<std::uint8_t> out(size);
  EXPECT_TRUE(png_image_write_to_memory(&img, out.data(), &size, 0, pixels.data, 0, nullptr)) << img.message;
  out.resize(size);
  return out;
}

void WriteBytes(const fs::path& p, const std::vector<std::uint8_t>& bytes) {
  std::ofstream(p, std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

std::vector<std::uint8_t> ReadBytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

class ModelBundleTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = fs::temp_directory_path() / ("mn_bundle_" + std::to_string(getpid()) + "_" +
                                       ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir);
    fs::create_directories(dir);
    model_path = (dir / "model.json").string();
  }
  void TearDown() override {
    fs::permissions(dir, fs::perms::owner_all);
    fs::remove_all(dir);
  }
  /// Saves the chain model and its textures; the test fails if that does not work.
  void SaveGood() {
    std::string err;
    ASSERT_EQ(save_model_bundle(model_path, model, textures, &err), Status::kOk) << err;
  }
  /// Loading fails with `status`, the error contains `part`, and *out is untouched.
  void ExpectLoadRefused(Status status, const std::string& part) {
    ModelBundle out;
    out.model.width = 7;  // a sentinel that must survive
    std::string err;
    EXPECT_EQ(load_model_bundle(model_path, &out, &err), status) << err;
    EXPECT_NE(err.find(part), std::string::npos) << "error was: " << err;
    EXPECT_EQ(out.model.width, 7);
    EXPECT_TRUE(out.model.links.empty());
    EXPECT_TRUE(out.textures.empty());
  }
  /// Where the saved model keeps link i's texture (its generation's name).
  fs::path Tex(std::size_t i) const {
    Model saved;
    EXPECT_EQ(load_model(model_path, &saved, nullptr), Status::kOk);
    return i < saved.links.size() ? dir / saved.links[i].texture : dir / "missing";
  }
  /// Nothing at all in the directory (no model, no texture, no temporary file).
  bool DirEmpty() const { return fs::is_empty(dir); }

  fs::path dir;
  std::string model_path;
  Model model = ChainModel();
  std::vector<cv::Mat> textures = RandomTextures(ChainModel());
};

TEST_F(ModelBundleTest, RoundTripsEveryPixelExactly) {
  SaveGood();
  // The first generation's names, whatever the names in the model saved.
  EXPECT_EQ(Tex(0), dir / "model.1.link0.png");
  EXPECT_EQ(Tex(1), dir / "model.1.link3.png");
  EXPECT_EQ(Tex(2), dir / "model.1.link7.png");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 4);
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << "a temporary file left: " << e.path();
  ModelBundle b;
  std::string err;
  ASSERT_EQ(load_model_bundle(model_path, &b, &err), Status::kOk) << err;
  ASSERT_EQ(b.model.links.size(), 3u);
  EXPECT_EQ(b.model.links[2].texture, "model.1.link7.png");  // and the saved model records it
  EXPECT_EQ(b.model.links[1].bbox.w, 33);
  EXPECT_EQ(b.model.joints.size(), 2u);
  ASSERT_EQ(b.textures.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_TRUE(SameBytes(b.textures[i], textures[i])) << "texture " << i;

  // The file is a plain 8-bit RGBA PNG (IHDR: bit depth 8, colour type 6) that any
  // PNG reader takes.
  const auto png = ReadBytes(Tex(1));
  ASSERT_GT(png.size(), 26u);
  EXPECT_EQ(png[1], 'P');
  EXPECT_EQ(png[24], 8);
  EXPECT_EQ(png[25], 6);
}

TEST_F(ModelBundleTest, TexturesMayLiveInAFolderBelowTheModel) {
  // The library saves beside model.json; a model put together by hand may use a folder.
  SaveGood();
  fs::create_directories(dir / "tex");
  fs::rename(Tex(1), dir / "tex" / "upper.png");
  Model m;
  ASSERT_EQ(load_model(model_path, &m, nullptr), Status::kOk);
  m.links[1].texture = "tex/upper.png";
  ASSERT_EQ(save_model(model_path, m, nullptr), Status::kOk);
  ModelBundle b;
  std::string err;
  ASSERT_EQ(load_model_bundle(model_path, &b, &err), Status::kOk) << err;
  EXPECT_EQ(b.model.links[1].texture, "tex/upper.png");
  EXPECT_TRUE(SameBytes(b.textures[1], textures[1]));
}

TEST_F(ModelBundleTest, ReadsOtherPngTypesAsRgba) {
  SaveGood();
  // Link 3's texture as 8-bit gray, link 7's as RGB without alpha: libpng converts them.
  cv::Mat gray(21, 33, CV_8UC1), rgb(9, 17, CV_8UC3);
  cv::randu(gray, 0, 256);
  cv::randu(rgb, 0, 256);
  WriteBytes(Tex(1), EncodePng(gray, PNG_FORMAT_GRAY));
  WriteBytes(Tex(2), EncodePng(rgb, PNG_FORMAT_RGB));
  ModelBundle b;
  std::string err;
  ASSERT_EQ(load_model_bundle(model_path, &b, &err), Status::kOk) << err;
  for (int y = 0; y < gray.rows; ++y)
    for (int x = 0; x < gray.cols; ++x) {
      const auto p = b.textures[1].at<cv::Vec4b>(y, x);
      const std::uint8_t g = gray.at<std::uint8_t>(y, x);
      ASSERT_EQ(p, cv::Vec4b(g, g, g, 255)) << x << "," << y;
    }
  for (int y = 0; y < rgb.rows; ++y)
    for (int x = 0; x < rgb.cols; ++x) {
      const auto p = b.textures[2].at<cv::Vec4b>(y, x);
      const auto c = rgb.at<cv::Vec3b>(y, x);
      ASSERT_EQ(p, cv::Vec4b(c[0], c[1], c[2], 255)) << x << "," << y;
    }
}

TEST_F(ModelBundleTest, RefusesTextureNamesThatLeaveTheModelsFolder) {
  // load_model already refuses these in the JSON; the texture half checks on its own too,
  // for models that did not come from a file.
  const std::vector<std::string> names = {
      "/etc/passwd", "../link0.png", "tex/../../link0.png", "..", "tex/", ".", std::string("link0.png\0x", 11)};
  for (const std::string& name : names) {
    Model m = ChainModel();
    m.links[1].texture = name;
    std::vector<cv::Mat> out;
    std::string err;
    EXPECT_EQ(load_model_textures(model_path, m, &out, &err), Status::kCorruptData) << name;
    EXPECT_NE(err.find("link 3"), std::string::npos) << err;
    EXPECT_TRUE(out.empty());
  }
  // In model.json itself, with the file named.
  SaveGood();
  std::string text;
  ASSERT_EQ(read_text_file(model_path, &text, nullptr), Status::kOk);
  text.replace(text.find("\"model.1.link3.png\""), 19, "\"../link3.png\"");
  ASSERT_EQ(write_file_atomic(model_path, text, nullptr), Status::kOk);
  ExpectLoadRefused(Status::kCorruptData, model_path);
}

TEST_F(ModelBundleTest, RefusesAMissingTexture) {
  SaveGood();
  fs::remove(Tex(1));
  ExpectLoadRefused(Status::kIoError, Tex(1).string() + ": cannot read link 3's texture: cannot open");
}

TEST_F(ModelBundleTest, RefusesATextureThatIsADirectory) {
  SaveGood();
  fs::remove(Tex(1));
  fs::create_directory(Tex(1));
  ExpectLoadRefused(Status::kIoError, Tex(1).string());
}

TEST_F(ModelBundleTest, RefusesATextureOfTheWrongSize) {
  SaveGood();
  cv::Mat other(21, 34, CV_8UC4, cv::Scalar(1, 2, 3, 4));
  WriteBytes(Tex(1), EncodePng(other, PNG_FORMAT_RGBA));
  ExpectLoadRefused(Status::kCorruptData, "texture is 34x21 but the link's box is 33x21");
}

TEST_F(ModelBundleTest, RefusesATruncatedPng) {
  SaveGood();
  auto png = ReadBytes(Tex(0));
  png.resize(png.size() / 2);
  WriteBytes(Tex(0), png);
  ExpectLoadRefused(Status::kCorruptData, Tex(0).string());
}

TEST_F(ModelBundleTest, RefusesAFileThatIsNotAPng) {
  SaveGood();
  WriteBytes(Tex(2), {'G', 'I', 'F', '8', '9', 'a', 0, 0, 0, 0});
  ExpectLoadRefused(Status::kCorruptData, "not a PNG (no PNG signature)");
  WriteBytes(Tex(2), {});
  ExpectLoadRefused(Status::kCorruptData, Tex(2).string() + ": link 7's texture: not a PNG");
  // A PNG signature and then nothing that libpng can read.
  WriteBytes(Tex(2), {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n', 0, 0, 0});
  ExpectLoadRefused(Status::kCorruptData, "not a readable PNG");
}

TEST_F(ModelBundleTest, RefusesAPngWithADamagedChecksum) {
  SaveGood();
  auto png = ReadBytes(Tex(1));
  png[png.size() / 2] ^= 0x5A;  // inside IDAT: its CRC no longer matches
  WriteBytes(Tex(1), png);
  ExpectLoadRefused(Status::kCorruptData, "link 3's texture");
}

TEST_F(ModelBundleTest, NeverHalfLoadsAModelWhoseLastTextureIsCorrupt) {
  SaveGood();
  // model.json and the first two textures are fine; only the last one fails.
  auto png = ReadBytes(Tex(2));
  png.resize(png.size() - 20);
  WriteBytes(Tex(2), png);
  ExpectLoadRefused(Status::kCorruptData, "link7.png");
  // A bad model.json is refused as load_model refuses it.
  std::ofstream(model_path) << "{\"format\":\"marionette-model\"";
  ExpectLoadRefused(Status::kCorruptData, model_path);
  fs::remove(model_path);
  ExpectLoadRefused(Status::kIoError, model_path);
}

TEST_F(ModelBundleTest, SaveChecksEverythingBeforeWritingAnything) {
  std::string err;
  auto refused = [&](const Model& m, const std::vector<cv::Mat>& t, const std::string& part) {
    EXPECT_EQ(save_model_bundle(model_path, m, t, &err), Status::kInvalidArgument) << part;
    EXPECT_NE(err.find(part), std::string::npos) << "error was: " << err;
    EXPECT_EQ(err.rfind(model_path, 0), 0u) << err;
    EXPECT_TRUE(DirEmpty()) << part;
  };
  Model bad = model;
  bad.links[1].parent = 42;
  refused(bad, textures, "invalid model");
  refused(model, {textures[0], textures[1]}, "2 textures for 3 links");
  std::vector<cv::Mat> t = textures;
  t[1] = cv::Mat(21, 33, CV_8UC3, cv::Scalar(1, 2, 3));
  refused(model, t, "not 8-bit RGBA");
  t = textures;
  t[2] = cv::Mat(10, 17, CV_8UC4);
  refused(model, t, "17x10 but its box is 17x9");
  Model empty_box = model;
  empty_box.links[2].bbox.w = 0;
  t = textures;
  t[2] = cv::Mat();
  refused(empty_box, t, "a PNG cannot be empty");
}

TEST_F(ModelBundleTest, SaveChoosesItsOwnTextureNames) {
  // Names a caller gives (clashing, temporary-like, the model's own) do not matter.
  model.links[0].texture = "model.json";
  model.links[1].texture = "link0.png";
  model.links[2].texture = "link3.png.tmp.Ab12Cd";
  SaveGood();
  EXPECT_EQ(Tex(0), dir / "model.1.link0.png");
  EXPECT_EQ(Tex(2), dir / "model.1.link7.png");
  ModelBundle b;
  std::string err;
  ASSERT_EQ(load_model_bundle(model_path, &b, &err), Status::kOk) << err;
}

TEST_F(ModelBundleTest, ASaveOverADirectoryOrToNoNameWritesNothing) {
  fs::create_directories(dir / "model.json" / "keep");
  std::string err;
  EXPECT_EQ(save_model_bundle(model_path, model, textures, &err), Status::kIoError);
  EXPECT_NE(err.find("is a directory"), std::string::npos) << err;
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1) << "only the directory";
  EXPECT_EQ(save_model_bundle("", model, textures, &err), Status::kIoError);
  EXPECT_NE(err.find("names no model file"), std::string::npos) << err;
  EXPECT_EQ(save_model_bundle((dir / "").string(), model, textures, &err), Status::kIoError);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);
}

TEST_F(ModelBundleTest, ASecondSaveReplacesTheFirstGenerationWhole) {
  SaveGood();
  const auto first = Tex(1);
  textures = RandomTextures(model, 9);
  SaveGood();
  EXPECT_EQ(Tex(1), dir / "model.2.link3.png");
  EXPECT_FALSE(fs::exists(first)) << "the old generation is removed";
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 4);
  ModelBundle b;
  std::string err;
  ASSERT_EQ(load_model_bundle(model_path, &b, &err), Status::kOk) << err;
  EXPECT_TRUE(SameBytes(b.textures[1], textures[1]));
}

TEST_F(ModelBundleTest, ASaveOverAnOlderWritersModelRemovesItsTextures) {
  // The older writer's names: link<ID>.png, and its temporary files.
  SaveGood();
  Model m;
  ASSERT_EQ(load_model(model_path, &m, nullptr), Status::kOk);
  for (std::size_t i = 0; i < m.links.size(); ++i) {
    const std::string old = "link" + std::to_string(m.links[i].id) + ".png";
    fs::rename(Tex(i), dir / old);
    m.links[i].texture = old;
  }
  ASSERT_EQ(save_model(model_path, m, nullptr), Status::kOk);
  WriteBytes(dir / "link3.png.tmp.Ab12Cd", {1, 2});
  WriteBytes(dir / "notes.txt", {1, 2});  // not ours: stays
  ModelBundle b;
  std::string err;
  ASSERT_EQ(load_model_bundle(model_path, &b, &err), Status::kOk) << "older models still load: " << err;
  SaveGood();
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
  EXPECT_EQ(names, (std::set<std::string>{"model.json", "model.1.link0.png", "model.1.link3.png", "model.1.link7.png",
                                          "notes.txt"}));
}

TEST_F(ModelBundleTest, AReadOnlyFolderWritesNothing) {
  if (geteuid() == 0) GTEST_SKIP() << "root writes into read-only folders; the directory tests above cover root";
  fs::permissions(dir, fs::perms::owner_read | fs::perms::owner_exec);
  std::string err;
  EXPECT_EQ(save_model_bundle(model_path, model, textures, &err), Status::kIoError);
  fs::permissions(dir, fs::perms::owner_all);
  EXPECT_TRUE(DirEmpty());
}

}  // namespace
}  // namespace mn
