#include "mhg/wire/delta_frame.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "mhg/wire/compact_frame.h"

namespace mhg::wire::delta {
namespace {

constexpr double kGridSteps = 65535.0;
// Codes stay within +-(2^29 - 1) (8192 scene sizes from the bounds), so a delta fits 31 bits
// and its width a 5-bit field.
constexpr double kCodeLimit = 536870911.0;
constexpr int kRotationComponents = 3;
constexpr int kComponentBits = compact::kComponentBits;
constexpr int kMaxRotationBits = kComponentBits + 1;  // a component's delta: -1023..1023
constexpr int kWidthBits = 5;                         // a position delta's width: 0..31 bits

enum Tag : uint32_t { kSame = 0, kRotationDelta = 1, kRotationWhole = 2 };

// Signed bits `v` needs (0 for 0): -2^(b-1) <= v < 2^(b-1).
int bitsOf(int64_t v) {
  if (v == 0) return 0;
  int b = 1;
  while (v < -(int64_t{1} << (b - 1)) || v > (int64_t{1} << (b - 1)) - 1) ++b;
  return b;
}

int component(uint32_t code, int k) { return static_cast<int>((code >> (kComponentBits * (2 - k))) & 0x3ffu); }
uint32_t largestOf(uint32_t code) { return code >> (kRotationComponents * kComponentBits); }

class BitWriter {
 public:
  explicit BitWriter(std::string* out) : out_(out) {}
  void put(uint64_t v, int bits) {
    if (bits == 0) return;
    if (bits < 64) v &= (uint64_t{1} << bits) - 1;
    acc_ |= v << fill_;
    const int room = 64 - fill_;
    if (bits >= room) {
      flushWord();
      acc_ = room < 64 ? v >> room : 0;
      fill_ = bits - room;
    } else {
      fill_ += bits;
    }
  }
  void finish() {
    for (int b = 0; b < fill_; b += 8) out_->push_back(static_cast<char>((acc_ >> b) & 0xff));
    acc_ = 0;
    fill_ = 0;
  }

 private:
  void flushWord() {
    for (int b = 0; b < 64; b += 8) out_->push_back(static_cast<char>((acc_ >> b) & 0xff));
  }
  std::string* out_;
  uint64_t acc_ = 0;
  int fill_ = 0;
};

class BitReader {
 public:
  BitReader(const std::string& in, size_t at) : in_(in), at_(at * 8) {}
  uint64_t get(int bits) {
    uint64_t v = 0;
    for (int b = 0; b < bits; ++b, ++at_) {
      const size_t byte = at_ / 8;
      if (byte < in_.size()) v |= static_cast<uint64_t>((static_cast<uint8_t>(in_[byte]) >> (at_ % 8)) & 1u) << b;
    }
    return v;
  }
  int64_t getSigned(int bits) {
    if (bits == 0) return 0;
    const uint64_t v = get(bits);
    const uint64_t sign = uint64_t{1} << (bits - 1);
    return static_cast<int64_t>(v ^ sign) - static_cast<int64_t>(sign);
  }
  size_t bitsRead() const { return at_; }

 private:
  const std::string& in_;
  size_t at_;
};

template <typename T>
void putValue(std::string* out, T v) {
  char bytes[sizeof v];
  std::memcpy(bytes, &v, sizeof v);  // little-endian hosts only (x86-64, aarch64)
  out->append(bytes, sizeof v);
}

template <typename T>
T getValue(const std::string& in, size_t at) {
  T v;
  std::memcpy(&v, in.data() + at, sizeof v);
  return v;
}

}  // namespace

Grid gridFor(const Vec3& boundsMin, const Vec3& boundsMax) {
  Grid g;
  const double side = (boundsMax - boundsMin).maxCoeff();
  for (int k = 0; k < 3; ++k) g.lo[k] = std::isfinite(boundsMin[k]) ? static_cast<float>(boundsMin[k]) : 0.0f;
  g.step = std::isfinite(side) && side > 0.0 ? static_cast<float>(side / kGridSteps) : 1e-6f;
  if (!(g.step > 0.0f)) g.step = 1e-6f;
  return g;
}

Codes quantise(const MotionFrame& frame, const std::vector<Vec3>& anchors, const Grid& grid) {
  const size_t n = std::min(frame.nodes.size(), anchors.size());
  Codes c;
  c.rotation.resize(n);
  c.position.resize(3 * n);
  for (size_t i = 0; i < n; ++i) {
    const Rigid& g = frame.nodes[i].global;
    c.rotation[i] = compact::packRotation(g.q);
    const Vec3 moved = g.apply(anchors[i]);
    for (int k = 0; k < 3; ++k) {
      double steps = std::round((moved[k] - grid.lo[k]) / grid.step);
      if (!std::isfinite(steps)) steps = 0.0;
      c.position[3 * i + k] = static_cast<int32_t>(std::clamp(steps, -kCodeLimit, kCodeLimit));
    }
  }
  return c;
}

Codes predict(const Codes& base, const Codes* prior) {
  if (!prior || prior->size() != base.size()) return base;
  Codes p = base;
  for (size_t i = 0; i < base.size(); ++i) {
    const uint32_t b = base.rotation[i], a = prior->rotation[i];
    if (largestOf(b) == largestOf(a)) {
      uint32_t code = largestOf(b) << (kRotationComponents * kComponentBits);
      for (int k = 0; k < kRotationComponents; ++k)
        code |= static_cast<uint32_t>(std::clamp(2 * component(b, k) - component(a, k), 0, 0x3ff))
                << (kComponentBits * (2 - k));
      p.rotation[i] = code;
    }
    for (int k = 0; k < 3; ++k) {
      const int64_t v = 2 * static_cast<int64_t>(base.position[3 * i + k]) - prior->position[3 * i + k];
      p.position[3 * i + k] = static_cast<int32_t>(
          std::clamp<int64_t>(v, -static_cast<int64_t>(kCodeLimit), static_cast<int64_t>(kCodeLimit)));
    }
  }
  return p;
}

void encode(const Grid& grid, const Codes& now, const Codes* against, std::string* out) {
  const size_t n = now.size();
  if (against && against->size() != n) against = nullptr;
  auto againstRotation = [&](size_t i) { return against ? against->rotation[i] : 0u; };
  auto againstPosition = [&](size_t i) { return against ? against->position[i] : 0; };
  // Widths: a node's position as wide as its widest change; rotations as wide as costs least,
  // the nodes whose change does not fit (or whose largest component moved) sent whole.
  std::vector<uint8_t> tag(n, kSame), rotationNeed(n, 0), positionBits(n, 0);
  size_t needCount[kMaxRotationBits + 1] = {};
  for (size_t i = 0; i < n; ++i) {
    bool changed = now.rotation[i] != againstRotation(i);
    for (int k = 0; k < 3; ++k) changed = changed || now.position[3 * i + k] != againstPosition(3 * i + k);
    if (!changed) continue;
    for (int k = 0; k < 3; ++k)
      positionBits[i] = static_cast<uint8_t>(std::max<int>(
          positionBits[i], bitsOf(static_cast<int64_t>(now.position[3 * i + k]) - againstPosition(3 * i + k))));
    if (largestOf(now.rotation[i]) != largestOf(againstRotation(i))) {
      tag[i] = kRotationWhole;
      continue;
    }
    tag[i] = kRotationDelta;
    int need = 0;
    for (int k = 0; k < kRotationComponents; ++k)
      need = std::max(need, bitsOf(component(now.rotation[i], k) - component(againstRotation(i), k)));
    rotationNeed[i] = static_cast<uint8_t>(need);
    ++needCount[need];
  }
  int rotationBits = 0;
  size_t bestCost = std::numeric_limits<size_t>::max();
  for (int b = 0; b <= kMaxRotationBits; ++b) {
    size_t cost = 0;
    for (int need = 0; need <= kMaxRotationBits; ++need)
      cost += needCount[need] * (need <= b ? kRotationComponents * b : 32);
    if (cost < bestCost) bestCost = cost, rotationBits = b;
  }
  for (size_t i = 0; i < n; ++i)
    if (tag[i] == kRotationDelta && rotationNeed[i] > rotationBits) tag[i] = kRotationWhole;

  out->clear();
  for (int k = 0; k < 3; ++k) putValue(out, grid.lo[k]);
  putValue(out, grid.step);
  out->push_back(static_cast<char>(rotationBits));
  BitWriter bits(out);
  for (size_t i = 0; i < n; ++i) bits.put(tag[i], 2);
  for (size_t i = 0; i < n; ++i) {
    if (tag[i] == kSame) continue;
    bits.put(positionBits[i], kWidthBits);
    if (tag[i] == kRotationWhole) {
      bits.put(now.rotation[i], 32);
    } else {
      for (int k = 0; k < kRotationComponents; ++k)
        bits.put(static_cast<uint64_t>(component(now.rotation[i], k) - component(againstRotation(i), k)), rotationBits);
    }
    for (int k = 0; k < 3; ++k)
      bits.put(static_cast<uint64_t>(static_cast<int64_t>(now.position[3 * i + k]) - againstPosition(3 * i + k)),
               positionBits[i]);
  }
  bits.finish();
}

bool decode(const std::string& in, size_t nodes, const Codes* against, const Grid* againstGrid, Grid* grid, Codes* out,
            std::string* error) {
  if (in.size() < kHeaderBytes) {
    *error = "delta frame has " + std::to_string(in.size()) + " bytes, less than its " + std::to_string(kHeaderBytes) +
             "-byte header";
    return false;
  }
  if (against && against->size() != nodes) {
    *error = "delta frame's base has " + std::to_string(against->size()) + " nodes, not " + std::to_string(nodes);
    return false;
  }
  Grid g;
  for (int k = 0; k < 3; ++k) g.lo[k] = getValue<float>(in, 4 * k);
  g.step = getValue<float>(in, 12);
  if (!std::isfinite(g.lo[0]) || !std::isfinite(g.lo[1]) || !std::isfinite(g.lo[2]) || !std::isfinite(g.step) ||
      !(g.step > 0.0f)) {
    *error = "delta frame's grid is not finite and positive";
    return false;
  }
  if (against && againstGrid && !(g == *againstGrid)) {
    *error = "delta frame is on another grid than its base";
    return false;
  }
  const int rotationBits = static_cast<uint8_t>(in[16]);
  if (rotationBits > kMaxRotationBits) {
    *error = "delta frame's rotation width (" + std::to_string(rotationBits) + " bits) is beyond " +
             std::to_string(kMaxRotationBits);
    return false;
  }
  // The tags first (`nodes` bounds them), then each changed node, stopping at the bytes' end.
  const size_t tagBytes = (2 * nodes + 7) / 8;
  if (in.size() - kHeaderBytes < tagBytes) {
    *error = "delta frame has " + std::to_string(in.size()) + " bytes, too few for " + std::to_string(nodes) + " nodes";
    return false;
  }
  BitReader bits(in, kHeaderBytes);
  std::vector<uint8_t> tag(nodes);
  for (size_t i = 0; i < nodes; ++i) {
    tag[i] = static_cast<uint8_t>(bits.get(2));
    if (tag[i] > kRotationWhole) {
      *error = "delta frame's node " + std::to_string(i) + " has the reserved tag 3";
      return false;
    }
  }
  Codes c;
  c.rotation.resize(nodes);
  c.position.resize(3 * nodes);
  for (size_t i = 0; i < nodes; ++i) {
    const uint32_t againstRotation = against ? against->rotation[i] : 0u;
    if (tag[i] == kSame) {
      c.rotation[i] = againstRotation;
      for (int k = 0; k < 3; ++k) c.position[3 * i + k] = against ? against->position[3 * i + k] : 0;
      continue;
    }
    const int positionBits = static_cast<int>(bits.get(kWidthBits));  // 0..31
    if (tag[i] == kRotationWhole) {
      c.rotation[i] = static_cast<uint32_t>(bits.get(32));
    } else {
      uint32_t code = largestOf(againstRotation) << (kRotationComponents * kComponentBits);
      for (int k = 0; k < kRotationComponents; ++k) {
        const int64_t v = component(againstRotation, k) + bits.getSigned(rotationBits);
        if (v < 0 || v > 0x3ff) {
          *error = "delta frame's node " + std::to_string(i) + " turns a rotation component out of its 10 bits";
          return false;
        }
        code |= static_cast<uint32_t>(v) << (kComponentBits * (2 - k));
      }
      c.rotation[i] = code;
    }
    for (int k = 0; k < 3; ++k) {
      const int64_t v = (against ? against->position[3 * i + k] : 0) + bits.getSigned(positionBits);
      if (v < -static_cast<int64_t>(kCodeLimit) || v > static_cast<int64_t>(kCodeLimit)) {
        *error = "delta frame's node " + std::to_string(i) + " moves beyond the grid's range";
        return false;
      }
      c.position[3 * i + k] = static_cast<int32_t>(v);
    }
    if ((bits.bitsRead() + 7) / 8 > in.size()) {
      *error =
          "delta frame has " + std::to_string(in.size()) + " bytes, its node " + std::to_string(i) + " runs past them";
      return false;
    }
  }
  if ((bits.bitsRead() + 7) / 8 != in.size()) {
    *error = "delta frame has " + std::to_string(in.size()) + " bytes, its nodes end at " +
             std::to_string((bits.bitsRead() + 7) / 8);
    return false;
  }
  *grid = g;
  *out = std::move(c);
  return true;
}

void toFrame(const Grid& grid, const Codes& codes, const std::vector<Vec3>& anchors, MotionFrame* out) {
  const size_t n = std::min(codes.size(), anchors.size());
  out->nodes.resize(anchors.size());
  for (size_t i = 0; i < n; ++i) {
    Rigid& g = out->nodes[i].global;
    g.q = compact::unpackRotation(codes.rotation[i]);
    Vec3 moved;
    for (int k = 0; k < 3; ++k)
      moved[k] = static_cast<double>(grid.lo[k]) + codes.position[3 * i + k] * static_cast<double>(grid.step);
    g.t = moved - g.q * anchors[i];
  }
}

double translationErrorBound(const Grid& grid, const Codes& codes) {
  int64_t largest = 0;
  for (int32_t c : codes.position) largest = std::max<int64_t>(largest, std::abs(static_cast<int64_t>(c)));
  const double top =
      std::max({std::abs(grid.lo[0]), std::abs(grid.lo[1]), std::abs(grid.lo[2])}) + largest * double{grid.step};
  return 0.5 * grid.step + 4.0 * std::numeric_limits<double>::epsilon() * top;
}

}  // namespace mhg::wire::delta
