// SPDX-License-Identifier: Apache-2.0
// Loading a model from hostile files: model.json or a texture that is a device, a FIFO,
// a directory, /proc/self/mem, a 2 GiB sparse file, a PNG claiming 16000x16000 pixels,
// 10 MB of "[", duplicate keys, 1e26 as a width, symbolic links out of the folder, and
// a link tree of 100,000 links; each refused quickly with its own reason.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/stat.h>

#include <chrono>

#include "model/model_io.h"
#include "test_files.h"

namespace mn {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

class ModelLimits : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = testing::ScratchDir();
    model_path = (dir / "model.json").string();
  }
  void TearDown() override { fs::remove_all(dir); }
  /// Saves a good model, so one file at a time can be made hostile.
  void SaveGood() {
    std::string err;
    ASSERT_EQ(save_model_bundle(model_path, good.model, good.textures, &err), Status::kOk) << err;
  }
  fs::path Texture(std::size_t i) {
    Model m;
    EXPECT_EQ(load_model(model_path, &m, nullptr), Status::kOk);
    return dir / m.links[i].texture;
  }
  /// Loading fails with `status` within a second, the error holding `part`.
  void ExpectRefused(Status status, const std::string& part) {
    ModelBundle out;
    std::string err;
    const auto t0 = Clock::now();
    EXPECT_EQ(load_model_bundle(model_path, &out, &err), status) << err;
    EXPECT_LT(SecondsSince(t0), 1.0) << err;
    EXPECT_NE(err.find(part), std::string::npos) << "error was: " << err;
    std::cout << "[ figure ] " << err << "\n";
  }
  fs::path dir;
  std::string model_path;
  ModelBundle good = testing::SmallModel(3, 1);
};

TEST_F(ModelLimits, ModelJsonThatIsNoRegularFileIsCalledWhatItIs) {
  fs::create_symlink("/dev/zero", model_path);
  ExpectRefused(Status::kIoError, "is a character device, not a regular file");
  fs::remove(model_path);
  ASSERT_EQ(::mkfifo(model_path.c_str(), 0600), 0);
  ExpectRefused(Status::kIoError, "is a FIFO, not a regular file");
  fs::remove(model_path);
  fs::create_directory(model_path);
  ExpectRefused(Status::kIoError, "is a directory, not a regular file");
  model_path = "/proc/self/mem";
  ExpectRefused(Status::kIoError, "read failed (Input/output error)");
}

TEST_F(ModelLimits, HugeOrDeepJsonCostsLittle) {
  testing::WriteAll(model_path, std::vector<std::uint8_t>(kModelMaxFileBytes + 1, ' '));
  ExpectRefused(Status::kIoError, "more than the limit of 16777216 bytes");
  rusage before{}, after{};
  getrusage(RUSAGE_SELF, &before);
  testing::WriteAll(model_path, std::vector<std::uint8_t>(10'000'000, '['));
  ExpectRefused(Status::kCorruptData, "nested deeper than 16 levels");
  getrusage(RUSAGE_SELF, &after);
  std::cout << "[ figure ] 10 MB of '[': peak RSS grew by " << (after.ru_maxrss - before.ru_maxrss) / 1024 << " MB\n";
  EXPECT_LT(after.ru_maxrss - before.ru_maxrss, 100 * 1024);
}

TEST_F(ModelLimits, DuplicateKeysAndHugeIntegersAreNamed) {
  Model m;
  std::string err;
  const std::string head = R"({"format":"marionette-model","version":1,)";
  const std::string tail = R"("reference_frame":0,"links":[],"joints":[]})";
  EXPECT_EQ(parse_model_json(head + R"("width":10,"width":20,"height":5,)" + tail, &m, &err), Status::kCorruptData);
  EXPECT_NE(err.find("duplicate key \"width\""), std::string::npos) << err;
  EXPECT_EQ(parse_model_json(head + R"("width":1e26,"height":5,)" + tail, &m, &err), Status::kCorruptData);
  EXPECT_NE(err.find("field \"width\" is out of range"), std::string::npos) << err;
  EXPECT_EQ(parse_model_json(head + R"("width":1.5,"height":5,)" + tail, &m, &err), Status::kCorruptData);
  EXPECT_NE(err.find("is not an integer"), std::string::npos) << err;
  EXPECT_EQ(parse_model_json(head + R"("width":10,"height":5,)" + tail, &m, &err), Status::kOk) << err;
}

/// The CRC of a PNG chunk (type and data), as the PNG standard defines it.
std::uint32_t Crc(const std::vector<std::uint8_t>& bytes) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::uint8_t b : bytes) {
    c ^= b;
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
  }
  return c ^ 0xFFFFFFFFu;
}

void Chunk(std::vector<std::uint8_t>* png, const char* type, const std::vector<std::uint8_t>& data) {
  auto be32 = [png](std::uint32_t v) {
    for (int s = 24; s >= 0; s -= 8) png->push_back(static_cast<std::uint8_t>(v >> s));
  };
  be32(static_cast<std::uint32_t>(data.size()));
  std::vector<std::uint8_t> body(type, type + 4);
  body.insert(body.end(), data.begin(), data.end());
  png->insert(png->end(), body.begin(), body.end());
  be32(Crc(body));
}

/// A PNG of a few hundred bytes whose header claims w x h RGBA pixels.
std::vector<std::uint8_t> PngBomb(std::uint32_t w, std::uint32_t h) {
  std::vector<std::uint8_t> png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  std::vector<std::uint8_t> ihdr;
  for (std::uint32_t v : {w, h})
    for (int s = 24; s >= 0; s -= 8) ihdr.push_back(static_cast<std::uint8_t>(v >> s));
  ihdr.insert(ihdr.end(), {8, 6, 0, 0, 0});
  Chunk(&png, "IHDR", ihdr);
  Chunk(&png, "IDAT", {0x78, 0x9c, 0x63, 0x60, 0, 0, 0, 2, 0, 1});
  Chunk(&png, "IEND", {});
  return png;
}

TEST_F(ModelLimits, TexturesAreBoundedBeforeTheirPixels) {
  SaveGood();
  testing::WriteAll(Texture(1), PngBomb(16000, 16000));
  ExpectRefused(Status::kCorruptData, "texture is 16000x16000 but the link's box is");
  fs::resize_file(Texture(1), std::uintmax_t{2} << 30);  // sparse: costs no disk
  ExpectRefused(Status::kIoError, "is 2147483648 bytes, more than the limit of 67108864 bytes");
}

TEST_F(ModelLimits, TextureSymlinksAreRefusedInsideOrOut) {
  // Refused even inside the folder: the library writes regular files only, and
  // O_NOFOLLOW refuses a link atomically where a check of its target could be raced.
  SaveGood();
  const fs::path tex = Texture(1);
  fs::rename(tex, dir / "real.png");
  fs::create_symlink(dir / "real.png", tex);
  ExpectRefused(Status::kIoError, "is a symbolic link");
  fs::remove(tex);
  fs::create_symlink("/dev/zero", tex);
  ExpectRefused(Status::kIoError, "is a symbolic link");
  fs::remove(tex);
  // A folder below the model that is a symbolic link to one outside it.
  const fs::path outside = dir.string() + "_outside";
  fs::create_directories(outside);
  fs::rename(dir / "real.png", outside / "t.png");
  fs::create_directory_symlink(outside, dir / "tex");
  Model m;
  ASSERT_EQ(load_model(model_path, &m, nullptr), Status::kOk);
  m.links[1].texture = "tex/t.png";
  ASSERT_EQ(save_model(model_path, m, nullptr), Status::kOk);
  ExpectRefused(Status::kIoError, "outside the model's");
  fs::remove_all(outside);
}

TEST_F(ModelLimits, ValidationIsLinearInTheLinks) {
  for (int n : {20'000, 100'000}) {
    Model m;
    m.width = m.height = 100;
    for (int i = 0; i < n; ++i) m.links.push_back({i, i - 1, {0, 0, 1, 1}, {0, 0}, 1, ""});
    const auto t0 = Clock::now();
    EXPECT_EQ(validate_model(m), "");
    const double s = SecondsSince(t0);
    std::cout << "[ figure ] validating a chain of " << n << " links: " << s << " s\n";
    EXPECT_LT(s, 5.0);
    m.links.front().parent = n - 1;  // the chain closed into one cycle
    EXPECT_EQ(validate_model(m), "link 0: parent chain has a cycle");
  }
}

}  // namespace
}  // namespace mn
