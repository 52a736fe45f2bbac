#include "mhg/scene/ply.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <vector>

#include "mhg/scene/format_error.h"

namespace mhg {
namespace {

enum class ScalarType { I8, U8, I16, U16, I32, U32, F32, F64 };

bool parseScalarType(const std::string& s, ScalarType* t) {
  static const std::map<std::string, ScalarType> kTypes = {
      {"char", ScalarType::I8},    {"int8", ScalarType::I8},     {"uchar", ScalarType::U8},
      {"uint8", ScalarType::U8},   {"short", ScalarType::I16},   {"int16", ScalarType::I16},
      {"ushort", ScalarType::U16}, {"uint16", ScalarType::U16},  {"int", ScalarType::I32},
      {"int32", ScalarType::I32},  {"uint", ScalarType::U32},    {"uint32", ScalarType::U32},
      {"float", ScalarType::F32},  {"float32", ScalarType::F32}, {"double", ScalarType::F64},
      {"float64", ScalarType::F64}};
  auto it = kTypes.find(s);
  if (it == kTypes.end()) return false;
  *t = it->second;
  return true;
}

size_t scalarSize(ScalarType t) {
  switch (t) {
    case ScalarType::I8: case ScalarType::U8: return 1;
    case ScalarType::I16: case ScalarType::U16: return 2;
    case ScalarType::I32: case ScalarType::U32: case ScalarType::F32: return 4;
    case ScalarType::F64: return 8;
  }
  return 0;
}

double decodeScalar(ScalarType t, const char* p) {
  switch (t) {
    case ScalarType::I8: { int8_t v; std::memcpy(&v, p, 1); return v; }
    case ScalarType::U8: { uint8_t v; std::memcpy(&v, p, 1); return v; }
    case ScalarType::I16: { int16_t v; std::memcpy(&v, p, 2); return v; }
    case ScalarType::U16: { uint16_t v; std::memcpy(&v, p, 2); return v; }
    case ScalarType::I32: { int32_t v; std::memcpy(&v, p, 4); return v; }
    case ScalarType::U32: { uint32_t v; std::memcpy(&v, p, 4); return v; }
    case ScalarType::F32: { float v; std::memcpy(&v, p, 4); return v; }
    case ScalarType::F64: { double v; std::memcpy(&v, p, 8); return v; }
  }
  return 0;
}

struct Property {
  std::string name;
  ScalarType type = ScalarType::F32;
  bool isList = false;
  ScalarType countType = ScalarType::U8;
};

struct Element {
  std::string name;
  size_t count = 0;
  std::vector<Property> properties;
};

// The fewest bytes a row of `e` can take: its scalars (a list at least its count) in binary;
// in ASCII, a character and a separator per value. So no count in a header can claim more
// rows than the file holds, whatever it says (a few bytes must not make the reader allocate
// gigabytes, or loop over rows of nothing for ever).
size_t minRowBytes(const Element& e, bool ascii) {
  size_t bytes = 0;
  for (const Property& p : e.properties) bytes += ascii ? 2 : scalarSize(p.isList ? p.countType : p.type);
  return bytes;
}

// Reads values one at a time from the body, in either encoding, with bounds checks.
class BodyReader {
 public:
  BodyReader(const std::string& file, const std::vector<char>& data, size_t offset, bool ascii)
      : file_(file), data_(data), pos_(offset), ascii_(ascii) {}

  double next(ScalarType t) {
    if (ascii_) return nextAscii();
    const size_t n = scalarSize(t);
    if (pos_ + n > data_.size()) throw FormatError(file_, "truncated: the vertex data ends early");
    double v = decodeScalar(t, data_.data() + pos_);
    pos_ += n;
    return v;
  }

 private:
  double nextAscii() {
    while (pos_ < data_.size() && std::isspace(static_cast<unsigned char>(data_[pos_]))) ++pos_;
    if (pos_ >= data_.size()) throw FormatError(file_, "truncated: the vertex data ends early");
    const char* begin = data_.data() + pos_;
    size_t len = 0;
    while (pos_ + len < data_.size() && !std::isspace(static_cast<unsigned char>(data_[pos_ + len]))) ++len;
    std::string token(begin, len);
    pos_ += len;
    char* end = nullptr;
    double v = std::strtod(token.c_str(), &end);
    if (end == token.c_str() || *end != '\0') throw FormatError(file_, "bad number '" + token + "'");
    return v;
  }

  const std::string& file_;
  const std::vector<char>& data_;
  size_t pos_;
  bool ascii_;
};

std::vector<char> readAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FormatError(path, "cannot open file");
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  in.seekg(0);
  std::vector<char> data(static_cast<size_t>(size));
  if (size > 0 && !in.read(data.data(), size)) throw FormatError(path, "cannot read file");
  return data;
}

}  // namespace

GaussianCloud readPly(const std::string& path) {
  const std::vector<char> data = readAll(path);
  // Header: lines up to "end_header".
  size_t pos = 0;
  auto nextLine = [&](std::string* line) {
    if (pos >= data.size()) return false;
    size_t end = pos;
    while (end < data.size() && data[end] != '\n') ++end;
    *line = std::string(data.data() + pos, end - pos);
    if (!line->empty() && line->back() == '\r') line->pop_back();
    pos = std::min(end + 1, data.size());
    return true;
  };
  std::string line;
  if (!nextLine(&line) || line != "ply") throw FormatError(path, "not a PLY file (no 'ply' magic)");
  bool ascii = false, haveFormat = false, haveEnd = false;
  std::vector<Element> elements;
  while (nextLine(&line)) {
    std::istringstream ls(line);
    std::string word;
    ls >> word;
    if (word == "format") {
      std::string fmt;
      ls >> fmt;
      if (fmt == "ascii") ascii = true;
      else if (fmt != "binary_little_endian")
        throw FormatError(path, "unsupported PLY format '" + fmt + "' (binary_little_endian or ascii)");
      haveFormat = true;
    } else if (word == "element") {
      Element e;
      long long count = -1;
      ls >> e.name >> count;
      if (!ls || count < 0) throw FormatError(path, "bad element line '" + line + "'");
      e.count = static_cast<size_t>(count);
      elements.push_back(e);
    } else if (word == "property") {
      if (elements.empty()) throw FormatError(path, "property before any element");
      Property p;
      std::string type;
      ls >> type;
      if (type == "list") {
        std::string countType, itemType;
        ls >> countType >> itemType >> p.name;
        p.isList = true;
        if (!parseScalarType(countType, &p.countType) || !parseScalarType(itemType, &p.type))
          throw FormatError(path, "bad list property '" + line + "'");
      } else {
        ls >> p.name;
        if (!parseScalarType(type, &p.type)) throw FormatError(path, "unknown property type '" + type + "'");
      }
      if (p.name.empty()) throw FormatError(path, "property without a name");
      elements.back().properties.push_back(p);
    } else if (word == "end_header") {
      haveEnd = true;
      break;
    } else if (word != "comment" && word != "obj_info" && !word.empty()) {
      throw FormatError(path, "unexpected header line '" + line + "'");
    }
  }
  if (!haveFormat) throw FormatError(path, "header has no format line");
  if (!haveEnd) throw FormatError(path, "header has no end_header");

  const Element* vertex = nullptr;
  for (const Element& e : elements)
    if (e.name == "vertex") vertex = &e;
  if (!vertex) throw FormatError(path, "no 'vertex' element");

  std::map<std::string, int> column;
  for (size_t i = 0; i < vertex->properties.size(); ++i) {
    if (vertex->properties[i].isList) continue;
    column[vertex->properties[i].name] = static_cast<int>(i);
  }
  auto require = [&](const std::string& name) {
    auto it = column.find(name);
    if (it == column.end()) throw FormatError(path, "missing vertex property '" + name + "'");
    return it->second;
  };
  int restCount = 0;
  while (column.count("f_rest_" + std::to_string(restCount))) ++restCount;
  int degree = -1;
  for (int d = 0; d <= 3; ++d)
    if (restCount == 3 * (shCoefficients(d) - 1)) degree = d;
  if (degree < 0)
    throw FormatError(path, std::to_string(restCount) + " f_rest properties match no SH degree (0, 9, 24 or 45)");

  const int cx = require("x"), cy = require("y"), cz = require("z");
  const int cdc[3] = {require("f_dc_0"), require("f_dc_1"), require("f_dc_2")};
  const int cop = require("opacity");
  const int csc[3] = {require("scale_0"), require("scale_1"), require("scale_2")};
  const int crot[4] = {require("rot_0"), require("rot_1"), require("rot_2"), require("rot_3")};
  std::vector<int> crest(restCount);
  for (int k = 0; k < restCount; ++k) crest[k] = require("f_rest_" + std::to_string(k));
  const int cnode = column.count("node_id") ? column["node_id"] : -1;

  // The last value of an ASCII file may end it without a separator: one byte of slack.
  const size_t bodyBytes = data.size() - pos + 1;
  for (const Element& e : elements) {
    const size_t row = minRowBytes(e, ascii);
    if (row > 0 && e.count > bodyBytes / row)
      throw FormatError(path, "truncated: element '" + e.name + "' claims " + std::to_string(e.count) +
                                  " rows, more than the " + std::to_string(bodyBytes - 1) + " bytes of data can hold");
    if (&e == vertex) break;
  }

  GaussianCloud cloud;
  cloud.resize(vertex->count, degree);
  BodyReader body(path, data, pos, ascii);
  std::vector<double> row(vertex->properties.size());
  for (const Element& e : elements) {
    const bool isVertex = &e == vertex;
    if (e.properties.empty() && !isVertex) continue;  // rows of nothing take no bytes
    for (size_t i = 0; i < e.count; ++i) {
      for (size_t k = 0; k < e.properties.size(); ++k) {
        const Property& p = e.properties[k];
        if (p.isList) {
          const double n = body.next(p.countType);
          // Written to fail on NaN too (a float count type can hold one).
          if (!(n >= 0 && n <= 1e6 && n == std::floor(n)))
            throw FormatError(path, "bad list length in element '" + e.name + "'");
          for (long j = 0; j < static_cast<long>(n); ++j) body.next(p.type);
          continue;
        }
        const double v = body.next(p.type);
        if (isVertex) row[k] = v;
      }
      if (!isVertex) continue;
      cloud.positions[3 * i] = static_cast<float>(row[cx]);
      cloud.positions[3 * i + 1] = static_cast<float>(row[cy]);
      cloud.positions[3 * i + 2] = static_cast<float>(row[cz]);
      for (int k = 0; k < 3; ++k) cloud.fDc[3 * i + k] = static_cast<float>(row[cdc[k]]);
      for (int k = 0; k < restCount; ++k) cloud.fRest[restCount * i + k] = static_cast<float>(row[crest[k]]);
      cloud.opacity[i] = static_cast<float>(row[cop]);
      for (int k = 0; k < 3; ++k) cloud.scales[3 * i + k] = static_cast<float>(row[csc[k]]);
      for (int k = 0; k < 4; ++k) cloud.rotations[4 * i + k] = static_cast<float>(row[crot[k]]);
      if (cnode >= 0) {
        const double id = row[cnode];
        if (!(id >= 0 && id < 2147483647.0 && id == std::floor(id)))
          throw FormatError(path, "vertex " + std::to_string(i) + " has an invalid node_id");
        cloud.nodeIds[i] = static_cast<int32_t>(id);
      }
    }
    if (isVertex) break;  // later elements are not needed
  }
  const std::string problem = cloud.validate();
  if (!problem.empty()) throw FormatError(path, problem);
  return cloud;
}

void writePly(const std::string& path, const GaussianCloud& cloud, PlyEncoding encoding, bool withNodeIds) {
  const std::string problem = cloud.validate();
  if (!problem.empty()) throw FormatError(path, "refusing to write an inconsistent cloud: " + problem);
  const int rest = cloud.restPerGaussian();
  std::ostringstream header;
  header << "ply\nformat " << (encoding == PlyEncoding::Ascii ? "ascii" : "binary_little_endian")
         << " 1.0\ncomment written by mhg\nelement vertex " << cloud.size() << "\n";
  for (const char* name : {"x", "y", "z", "nx", "ny", "nz", "f_dc_0", "f_dc_1", "f_dc_2"})
    header << "property float " << name << "\n";
  for (int k = 0; k < rest; ++k) header << "property float f_rest_" << k << "\n";
  for (const char* name : {"opacity", "scale_0", "scale_1", "scale_2", "rot_0", "rot_1", "rot_2", "rot_3"})
    header << "property float " << name << "\n";
  if (withNodeIds) header << "property int node_id\n";
  header << "end_header\n";

  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw FormatError(path, "cannot open for writing");
    out << header.str();
    const size_t floatsPerRow = 17 + rest;
    std::vector<float> row(floatsPerRow);
    std::string text;
    for (size_t i = 0; i < cloud.size(); ++i) {
      size_t k = 0;
      for (int j = 0; j < 3; ++j) row[k++] = cloud.positions[3 * i + j];
      for (int j = 0; j < 3; ++j) row[k++] = 0.0f;
      for (int j = 0; j < 3; ++j) row[k++] = cloud.fDc[3 * i + j];
      for (int j = 0; j < rest; ++j) row[k++] = cloud.fRest[rest * i + j];
      row[k++] = cloud.opacity[i];
      for (int j = 0; j < 3; ++j) row[k++] = cloud.scales[3 * i + j];
      for (int j = 0; j < 4; ++j) row[k++] = cloud.rotations[4 * i + j];
      if (encoding == PlyEncoding::BinaryLittleEndian) {
        out.write(reinterpret_cast<const char*>(row.data()), floatsPerRow * sizeof(float));
        if (withNodeIds) out.write(reinterpret_cast<const char*>(&cloud.nodeIds[i]), sizeof(int32_t));
      } else {
        text.clear();
        char buf[32];
        for (size_t j = 0; j < floatsPerRow; ++j) {
          std::snprintf(buf, sizeof buf, j ? " %.9g" : "%.9g", row[j]);
          text += buf;
        }
        if (withNodeIds) text += " " + std::to_string(cloud.nodeIds[i]);
        text += "\n";
        out << text;
      }
    }
    out.flush();
    if (!out) {
      std::remove(tmp.c_str());
      throw FormatError(path, "write failed");
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw FormatError(path, "cannot move the written file into place");
  }
}

}  // namespace mhg
