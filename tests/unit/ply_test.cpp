#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>

#include "../support/temp_dir.h"
#include "mhg/scene/format_error.h"
#include "mhg/scene/ply.h"

using namespace mhg;

namespace {

GaussianCloud randomCloud(size_t n, int degree, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-2.0f, 2.0f);
  GaussianCloud c;
  c.resize(n, degree);
  for (auto* v : {&c.positions, &c.fDc, &c.fRest, &c.opacity, &c.scales, &c.rotations})
    for (float& f : *v) f = u(rng);
  for (size_t i = 0; i < n; ++i) c.nodeIds[i] = static_cast<int32_t>(i % 5);
  return c;
}

void expectEqual(const GaussianCloud& a, const GaussianCloud& b) {
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(a.shDegree, b.shDegree);
  EXPECT_EQ(a.positions, b.positions);
  EXPECT_EQ(a.fDc, b.fDc);
  EXPECT_EQ(a.fRest, b.fRest);
  EXPECT_EQ(a.opacity, b.opacity);
  EXPECT_EQ(a.scales, b.scales);
  EXPECT_EQ(a.rotations, b.rotations);
  EXPECT_EQ(a.nodeIds, b.nodeIds);
}

std::string readFile(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}
void writeFile(const std::string& p, const std::string& s) {
  std::ofstream out(p, std::ios::binary);
  out << s;
}

// Expects readPly to throw a FormatError whose message names the file and contains `needle`.
void expectRejected(const std::string& path, const std::string& needle) {
  try {
    readPly(path);
    FAIL() << "accepted a bad file, expected '" << needle << "'";
  } catch (const FormatError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    EXPECT_NE(msg.find(needle), std::string::npos) << msg;
  }
}

}  // namespace

class PlyRoundTrip : public ::testing::TestWithParam<std::tuple<int, PlyEncoding>> {};

TEST_P(PlyRoundTrip, PreservesEveryAttribute) {
  const auto [degree, encoding] = GetParam();
  test::TempDir dir;
  const GaussianCloud cloud = randomCloud(137, degree, 11 + degree);
  writePly(dir.file("c.ply"), cloud, encoding);
  expectEqual(cloud, readPly(dir.file("c.ply")));
}

INSTANTIATE_TEST_SUITE_P(AllDegrees, PlyRoundTrip,
                         ::testing::Combine(::testing::Values(0, 1, 2, 3),
                                            ::testing::Values(PlyEncoding::BinaryLittleEndian, PlyEncoding::Ascii)));

TEST(Ply, HeaderIsTheInriaLayout) {
  test::TempDir dir;
  writePly(dir.file("c.ply"), randomCloud(3, 3, 1));
  const std::string s = readFile(dir.file("c.ply"));
  const std::string header = s.substr(0, s.find("end_header"));
  EXPECT_NE(header.find("format binary_little_endian 1.0"), std::string::npos);
  EXPECT_NE(header.find("property float nx"), std::string::npos);
  EXPECT_NE(header.find("property float f_rest_44"), std::string::npos);
  EXPECT_EQ(header.find("property float f_rest_45"), std::string::npos);
  EXPECT_LT(header.find("f_rest_44"), header.find("opacity"));
  EXPECT_LT(header.find("opacity"), header.find("scale_0"));
  EXPECT_LT(header.find("scale_2"), header.find("rot_0"));
  EXPECT_NE(header.find("property int node_id"), std::string::npos);
}

TEST(Ply, WithoutNodeIdsEveryGaussianIsOnTheRoot) {
  test::TempDir dir;
  writePly(dir.file("c.ply"), randomCloud(10, 0, 1), PlyEncoding::BinaryLittleEndian, false);
  const GaussianCloud c = readPly(dir.file("c.ply"));
  for (int32_t id : c.nodeIds) EXPECT_EQ(id, 0);
}

TEST(Ply, ToleratesUnknownPropertiesAndElements) {
  test::TempDir dir;
  const std::string text =
      "ply\nformat ascii 1.0\ncomment extra stuff\nelement camera 1\nproperty float fov\n"
      "element vertex 2\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\n"
      "property float f_dc_0\nproperty float f_dc_1\nproperty float f_dc_2\nproperty float opacity\n"
      "property float scale_0\nproperty float scale_1\nproperty float scale_2\nproperty float rot_0\n"
      "property float rot_1\nproperty float rot_2\nproperty float rot_3\nproperty double confidence\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
      "0.7\n"
      "1 2 3 255 0.1 0.2 0.3 0.5 -3 -3 -3 1 0 0 0 0.9\n"
      "4 5 6 12 0.4 0.5 0.6 -0.5 -2 -2 -2 0 1 0 0 0.1\n"
      "3 0 1 1\n";
  writeFile(dir.file("extra.ply"), text);
  const GaussianCloud c = readPly(dir.file("extra.ply"));
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c.shDegree, 0);
  EXPECT_FLOAT_EQ(c.positions[3], 4.0f);
  EXPECT_FLOAT_EQ(c.fDc[5], 0.6f);
  EXPECT_FLOAT_EQ(c.rotations[5], 1.0f);
}

TEST(Ply, RejectsTruncatedBinary) {
  test::TempDir dir;
  writePly(dir.file("c.ply"), randomCloud(20, 1, 2));
  std::string s = readFile(dir.file("c.ply"));
  writeFile(dir.file("t.ply"), s.substr(0, s.size() - 10));
  expectRejected(dir.file("t.ply"), "truncated");
}

TEST(Ply, RejectsNonFiniteValues) {
  test::TempDir dir;
  GaussianCloud c = randomCloud(5, 0, 3);
  writePly(dir.file("c.ply"), c);
  std::string s = readFile(dir.file("c.ply"));
  const size_t body = s.find("end_header\n") + 11;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(&s[body + 4], &nan, 4);  // y of the first Gaussian
  writeFile(dir.file("nan.ply"), s);
  expectRejected(dir.file("nan.ply"), "non-finite");
}

TEST(Ply, RejectsMissingProperty) {
  test::TempDir dir;
  writeFile(dir.file("m.ply"), "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nend_header\n1 2\n");
  expectRejected(dir.file("m.ply"), "missing vertex property 'z'");
}

TEST(Ply, RejectsShLayoutOfNoDegree) {
  test::TempDir dir;
  std::string h = "ply\nformat ascii 1.0\nelement vertex 1\n";
  for (const char* p : {"x", "y", "z", "f_dc_0", "f_dc_1", "f_dc_2", "f_rest_0", "f_rest_1", "opacity", "scale_0",
                        "scale_1", "scale_2", "rot_0", "rot_1", "rot_2", "rot_3"})
    h += std::string("property float ") + p + "\n";
  writeFile(dir.file("sh.ply"), h + "end_header\n0 0 0 0 0 0 0 0 0 0 0 0 1 0 0 0\n");
  expectRejected(dir.file("sh.ply"), "match no SH degree");
}

TEST(Ply, RejectsBadMagicFormatAndNodeIds) {
  test::TempDir dir;
  writeFile(dir.file("magic.ply"), "plx\n");
  expectRejected(dir.file("magic.ply"), "not a PLY");
  writeFile(dir.file("be.ply"), "ply\nformat binary_big_endian 1.0\nelement vertex 0\nend_header\n");
  expectRejected(dir.file("be.ply"), "unsupported PLY format");
  expectRejected(dir.file("absent.ply"), "cannot open");
  std::string h = "ply\nformat ascii 1.0\nelement vertex 1\n";
  for (const char* p : {"x", "y", "z", "f_dc_0", "f_dc_1", "f_dc_2", "opacity", "scale_0", "scale_1", "scale_2", "rot_0",
                        "rot_1", "rot_2", "rot_3"})
    h += std::string("property float ") + p + "\n";
  writeFile(dir.file("neg.ply"), h + "property int node_id\nend_header\n0 0 0 0 0 0 0 0 0 0 1 0 0 0 -4\n");
  expectRejected(dir.file("neg.ply"), "invalid node_id");
  writeFile(dir.file("zq.ply"), h + "end_header\n0 0 0 0 0 0 0 0 0 0 0 0 0 0\n");
  expectRejected(dir.file("zq.ply"), "zero rotation");
}

// Found by fuzz/ply_fuzz (UBSan): a list whose count type is float and whose count is NaN
// passed the range check and was converted to an integer.
TEST(Ply, RejectsNaNAndFractionalListLengths) {
  test::TempDir dir;
  std::string h = "ply\nformat binary_little_endian 1.0\nelement face 1\nproperty list float int idx\nelement vertex 0\n";
  for (const char* p : {"x", "y", "z", "f_dc_0", "f_dc_1", "f_dc_2", "opacity", "scale_0", "scale_1", "scale_2", "rot_0",
                        "rot_1", "rot_2", "rot_3"})
    h += std::string("property float ") + p + "\n";
  h += "end_header\n";
  for (const float count : {std::numeric_limits<float>::quiet_NaN(), 2.5f, -1.0f}) {
    std::string body(4, '\0');
    std::memcpy(&body[0], &count, 4);
    writeFile(dir.file("list.ply"), h + body + std::string(64, '\0'));
    expectRejected(dir.file("list.ply"), "bad list length");
  }
}

// Found by fuzz/ply_fuzz (a timeout): an element of no properties and 10^17 rows before the
// vertices looped for ever over nothing; and a header may not claim more vertices than the
// file's bytes can hold (it would have the reader allocate gigabytes for a 1 KB file).
TEST(Ply, CountsAreBoundedByTheData) {
  test::TempDir dir;
  std::string props;
  for (const char* p : {"x", "y", "z", "f_dc_0", "f_dc_1", "f_dc_2", "opacity", "scale_0", "scale_1", "scale_2", "rot_0",
                        "rot_1", "rot_2", "rot_3"})
    props += std::string("property float ") + p + "\n";
  writeFile(dir.file("empty_rows.ply"), "ply\nformat ascii 1.0\nelement junk 99999999999999999\nelement vertex 1\n" +
                                            props + "end_header\n0 0 0 0 0 0 0 0 0 0 1 0 0 0\n");
  EXPECT_EQ(readPly(dir.file("empty_rows.ply")).size(), 1u);
  writeFile(dir.file("many.ply"), "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\n" + props +
                                      "end_header\n" + std::string(56, '\0'));
  expectRejected(dir.file("many.ply"), "claims 4000000000 rows, more than the 56 bytes");
  writeFile(dir.file("many_ascii.ply"), "ply\nformat ascii 1.0\nelement vertex 2\n" + props +
                                            "end_header\n0 0 0 0 0 0 0 0 0 0 1 0 0 0\n");
  expectRejected(dir.file("many_ascii.ply"), "claims 2 rows");
  // Exactly enough bytes is enough: the last value without a newline.
  writeFile(dir.file("tight.ply"), "ply\nformat ascii 1.0\nelement vertex 1\n" + props + "end_header\n0 0 0 0 0 0 0 0 0 0 1 0 0 0");
  EXPECT_EQ(readPly(dir.file("tight.ply")).size(), 1u);
}

TEST(Ply, FailedWriteKeepsTheExistingFile) {
  test::TempDir dir;
  const GaussianCloud good = randomCloud(4, 0, 5);
  writePly(dir.file("keep.ply"), good);
  GaussianCloud bad = good;
  bad.positions[0] = std::numeric_limits<float>::infinity();
  EXPECT_THROW(writePly(dir.file("keep.ply"), bad), FormatError);
  expectEqual(good, readPly(dir.file("keep.ply")));
}
