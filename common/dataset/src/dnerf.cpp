#include "mhg/dataset/dnerf.h"

#include <stb_image.h>
#include <stb_image_write.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "mhg/scene/format_error.h"

namespace mhg::dataset {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// Why a file stb_image could not open is of no use: `unreadable` where it is there, `missing`
// where it is not, or the file system's word (a name too long...). Never throws: a frame's
// name comes from the JSON and may be anything.
std::string whyUnusable(const std::string& path, const std::string& unreadable, const std::string& missing) {
  std::error_code ec;
  if (fs::exists(path, ec)) return unreadable;
  return ec ? "cannot be looked up: " + ec.message() : missing;
}

// Straight-alpha RGB(A) pixels as premultiplied colour + alpha, box-filtered by `factor`, then
// composited over the background.
Image loadImage(const std::string& path, const ReadOptions& o) {
  int w = 0, h = 0, channels = 0;
  if (!stbi_info(path.c_str(), &w, &h, &channels)) {
    throw FormatError(path, whyUnusable(path, std::string("not a readable image: ") + stbi_failure_reason(),
                                        "missing image"));
  }
  const bool hasAlpha = channels == 4 || channels == 2;
  unsigned char* data = stbi_load(path.c_str(), &w, &h, &channels, 4);
  if (!data) throw FormatError(path, std::string("cannot decode image: ") + stbi_failure_reason());
  const int f = o.downscale;
  if (w < f || h < f) {
    stbi_image_free(data);
    throw FormatError(path, "image of " + std::to_string(w) + "x" + std::to_string(h) + " is smaller than the downscale factor");
  }
  Image img;
  img.width = w / f;
  img.height = h / f;
  img.color.assign(3 * static_cast<size_t>(img.width) * img.height, 0.0f);
  img.alpha.assign(static_cast<size_t>(img.width) * img.height, 0.0f);
  const float norm = 1.0f / (255.0f * f * f);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      float c[3] = {0, 0, 0}, a = 0;
      for (int dy = 0; dy < f; ++dy)
        for (int dx = 0; dx < f; ++dx) {
          const unsigned char* p = &data[4 * ((static_cast<size_t>(y) * f + dy) * w + x * f + dx)];
          const float alpha = hasAlpha ? p[3] / 255.0f : 1.0f;
          for (int k = 0; k < 3; ++k) c[k] += p[k] * alpha;
          a += hasAlpha ? p[3] : 255.0f;
        }
      const size_t i = static_cast<size_t>(y) * img.width + x;
      img.alpha[i] = a * norm;
      for (int k = 0; k < 3; ++k) img.color[3 * i + k] = c[k] * norm + (1.0f - img.alpha[i]) * o.background[k];
    }
  stbi_image_free(data);
  return img;
}

// Instance ids of a mask image (8- or 16-bit grey), sampled at each block's centre.
std::vector<int32_t> loadMask(const std::string& path, int factor, int width, int height) {
  int w = 0, h = 0, channels = 0;
  if (!stbi_info(path.c_str(), &w, &h, &channels))
    throw FormatError(path, whyUnusable(path, "not a readable mask image", "missing mask for this frame"));
  if (w / factor != width || h / factor != height)
    throw FormatError(path, "mask is " + std::to_string(w) + "x" + std::to_string(h) + ", its image " +
                                std::to_string(width * factor) + "x" + std::to_string(height * factor));
  std::vector<int32_t> ids(static_cast<size_t>(width) * height);
  const bool wide = stbi_is_16_bit(path.c_str());
  void* data = wide ? static_cast<void*>(stbi_load_16(path.c_str(), &w, &h, &channels, 1))
                    : static_cast<void*>(stbi_load(path.c_str(), &w, &h, &channels, 1));
  if (!data) throw FormatError(path, std::string("cannot decode mask: ") + stbi_failure_reason());
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const size_t src = static_cast<size_t>(y * factor + factor / 2) * w + x * factor + factor / 2;
      ids[static_cast<size_t>(y) * width + x] =
          wide ? static_cast<const uint16_t*>(data)[src] : static_cast<const uint8_t*>(data)[src];
    }
  stbi_image_free(data);
  return ids;
}

Eigen::Matrix4d matrix(const json& m, const std::string& file, size_t frame) {
  const std::string where = "frames[" + std::to_string(frame) + "].transform_matrix";
  if (!m.is_array() || m.size() < 3) throw FormatError(file, where + " is not a 4x4 matrix");
  Eigen::Matrix4d out = Eigen::Matrix4d::Identity();
  for (size_t r = 0; r < m.size() && r < 4; ++r) {
    if (!m[r].is_array() || m[r].size() != 4) throw FormatError(file, where + " is not a 4x4 matrix");
    for (size_t c = 0; c < 4; ++c) {
      if (!m[r][c].is_number()) throw FormatError(file, where + " has a non-number");
      out(r, c) = m[r][c].get<double>();
      if (!std::isfinite(out(r, c))) throw FormatError(file, where + " has a non-finite entry");
    }
  }
  const Mat3 rot = out.block<3, 3>(0, 0);
  if ((rot.transpose() * rot - Mat3::Identity()).cwiseAbs().maxCoeff() > 1e-3)
    throw FormatError(file, where + " does not have a rotation in its upper-left 3x3");
  return out;
}

std::string baseName(const std::string& filePath) { return fs::path(filePath).filename().string(); }

std::vector<int> maskLevels(const fs::path& root) {
  std::vector<int> levels;
  std::error_code ec;
  if (!fs::is_directory(root, ec)) return levels;
  for (const auto& entry : fs::directory_iterator(root, ec)) {
    const std::string n = entry.path().filename().string();
    // At most 4 digits: a level is a small number, and std::stoi would throw past int.
    if (entry.is_directory(ec) && !n.empty() && n.size() <= 4 && std::all_of(n.begin(), n.end(), ::isdigit))
      levels.push_back(std::stoi(n));
  }
  std::sort(levels.begin(), levels.end());
  for (size_t i = 0; i < levels.size(); ++i)
    if (levels[i] != static_cast<int>(i) + 1)
      throw FormatError(root.string(), "mask levels must be 1..L without gaps");
  return levels;
}

}  // namespace

Split readSplit(const std::string& dir, const std::string& split, const ReadOptions& options) {
  if (options.downscale < 1 || options.downscale > 64) throw FormatError(dir, "downscale must be 1..64");
  const std::string file = (fs::path(dir) / ("transforms_" + split + ".json")).string();
  std::ifstream in(file);
  if (!in) throw FormatError(file, "missing (is " + dir + " a D-NeRF/Blender dataset?)");
  json j;
  try {
    in >> j;
  } catch (const json::exception& e) {
    throw FormatError(file, std::string("bad JSON: ") + e.what());
  }
  if (!j.is_object() || !j.contains("camera_angle_x") || !j["camera_angle_x"].is_number())
    throw FormatError(file, "needs a number camera_angle_x");
  if (!j.contains("frames") || !j["frames"].is_array() || j["frames"].empty())
    throw FormatError(file, "needs a non-empty frames array");
  Split out;
  out.name = split;
  out.cameraAngleX = j["camera_angle_x"].get<double>();
  if (!(out.cameraAngleX > 0.0 && out.cameraAngleX < M_PI)) throw FormatError(file, "camera_angle_x must be in (0, pi)");
  const fs::path maskRoot = options.maskRoot.empty() ? fs::path(dir) / "masks" : fs::path(options.maskRoot);
  const std::vector<int> levels = options.masks ? maskLevels(maskRoot / split) : std::vector<int>{};

  const json& frames = j["frames"];
  for (size_t k = 0; k < frames.size(); ++k) {
    const json& f = frames[k];
    const std::string where = "frames[" + std::to_string(k) + "]";
    if (!f.is_object() || !f.contains("file_path") || !f["file_path"].is_string())
      throw FormatError(file, where + " needs a string file_path");
    View v;
    v.name = f["file_path"].get<std::string>();
    if (f.contains("time")) {
      if (!f["time"].is_number()) throw FormatError(file, where + ".time is not a number");
      v.time = f["time"].get<double>();
      if (!(v.time >= 0.0 && v.time <= 1.0)) throw FormatError(file, where + ".time must be in [0, 1]");
    }
    if (!f.contains("transform_matrix")) throw FormatError(file, where + " needs a transform_matrix");
    const Eigen::Matrix4d c2w = matrix(f["transform_matrix"], file, k);
    std::string image = (fs::path(dir) / v.name).lexically_normal().string();
    if (fs::path(image).extension().empty()) image += ".png";
    v.image = loadImage(image, options);
    if (!out.views.empty() && (v.image.width != out.width() || v.image.height != out.height()))
      throw FormatError(image, "is " + std::to_string(v.image.width * options.downscale) + "x" +
                                   std::to_string(v.image.height * options.downscale) + ", the split's first image " +
                                   std::to_string(out.width() * options.downscale) + "x" +
                                   std::to_string(out.height() * options.downscale));
    v.camera = Camera::fromBlender(c2w, out.cameraAngleX, v.image.width, v.image.height);
    for (int level : levels) {
      const fs::path mask = maskRoot / split / std::to_string(level) / (baseName(v.name) + ".png");
      v.masks.push_back(loadMask(mask.string(), options.downscale, v.image.width, v.image.height));
    }
    out.views.push_back(std::move(v));
  }
  return out;
}

void writeSplit(const std::string& dir, const Split& split) {
  json frames = json::array();
  std::error_code ec;
  for (const View& v : split.views) {
    const fs::path image = fs::path(dir) / (v.name + ".png");
    fs::create_directories(image.parent_path(), ec);
    if (ec) throw FormatError(image.parent_path().string(), "cannot create folder: " + ec.message());
    const Image& img = v.image;
    const size_t pixels = static_cast<size_t>(img.width) * img.height;
    const bool transparent = std::any_of(img.alpha.begin(), img.alpha.end(), [](float a) { return a < 1.0f - 0.5f / 255; });
    const int channels = transparent ? 4 : 3;
    std::vector<unsigned char> bytes(channels * pixels);
    for (size_t p = 0; p < pixels; ++p) {
      const float a = img.alpha.empty() ? 1.0f : img.alpha[p];
      for (int c = 0; c < 3; ++c) {
        const float straight = transparent ? (a > 0 ? img.color[3 * p + c] / a : 0.0f) : img.color[3 * p + c];
        bytes[channels * p + c] = static_cast<unsigned char>(std::lround(255.0f * std::clamp(straight, 0.0f, 1.0f)));
      }
      if (transparent) bytes[4 * p + 3] = static_cast<unsigned char>(std::lround(255.0f * std::clamp(a, 0.0f, 1.0f)));
    }
    if (!stbi_write_png(image.string().c_str(), img.width, img.height, channels, bytes.data(), channels * img.width))
      throw FormatError(image.string(), "cannot write PNG");
    for (size_t l = 0; l < v.masks.size(); ++l) {
      const fs::path mask = fs::path(dir) / "masks" / split.name / std::to_string(l + 1) / (baseName(v.name) + ".png");
      fs::create_directories(mask.parent_path(), ec);
      if (ec) throw FormatError(mask.parent_path().string(), "cannot create folder: " + ec.message());
      // stb writes 8-bit PNGs only, so ids are kept in 0..255 (the reader also takes 16-bit).
      std::vector<unsigned char> ids(pixels);
      for (size_t p = 0; p < pixels; ++p) {
        if (v.masks[l][p] < 0 || v.masks[l][p] > 255) throw FormatError(mask.string(), "mask ids must be in 0..255");
        ids[p] = static_cast<unsigned char>(v.masks[l][p]);
      }
      if (!stbi_write_png(mask.string().c_str(), img.width, img.height, 1, ids.data(), img.width))
        throw FormatError(mask.string(), "cannot write PNG");
    }
    const Eigen::Matrix4d m = v.camera.toBlender();
    json rows = json::array();
    for (int r = 0; r < 4; ++r) rows.push_back({m(r, 0), m(r, 1), m(r, 2), m(r, 3)});
    frames.push_back({{"file_path", v.name}, {"time", v.time}, {"transform_matrix", rows}});
  }
  const fs::path file = fs::path(dir) / ("transforms_" + split.name + ".json");
  std::ofstream out(file);
  out << json{{"camera_angle_x", split.cameraAngleX}, {"frames", frames}}.dump(2) << "\n";
  if (!out) throw FormatError(file.string(), "cannot write");
}

}  // namespace mhg::dataset
