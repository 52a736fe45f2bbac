#include "mhg/wire/convert.h"

#include <cstring>
#include <stdexcept>

#include "mhg/wire/compact_frame.h"

namespace mhg::wire {
namespace {

template <typename T>
void putBytes(const T* data, size_t n, std::string* out) {
  out->assign(reinterpret_cast<const char*>(data), n * sizeof(T));
}

template <typename T>
bool getBytes(const std::string& in, size_t n, T* out) {
  if (in.size() != n * sizeof(T)) return false;
  if (n) std::memcpy(out, in.data(), in.size());  // an empty vector's data() may be null
  return true;
}

}  // namespace

v1::Vec3 toProto(const Vec3& v) {
  v1::Vec3 p;
  p.set_x(v.x());
  p.set_y(v.y());
  p.set_z(v.z());
  return p;
}

Vec3 fromProto(const v1::Vec3& v) { return {v.x(), v.y(), v.z()}; }

v1::EdgeType toProto(EdgeType e) {
  switch (e) {
    case EdgeType::Root:
      return v1::EDGE_TYPE_ROOT;
    case EdgeType::Unconstrained:
      return v1::EDGE_TYPE_UC;
    case EdgeType::Rigid:
      return v1::EDGE_TYPE_RC;
    case EdgeType::NonRigid:
      return v1::EDGE_TYPE_NC;
  }
  return v1::EDGE_TYPE_UNSPECIFIED;
}

v1::FreezeMode toProto(FreezeMode m) {
  switch (m) {
    case FreezeMode::None:
      return v1::FREEZE_MODE_NONE;
    case FreezeMode::Rest:
      return v1::FREEZE_MODE_REST;
    case FreezeMode::Hold:
      return v1::FREEZE_MODE_HOLD;
  }
  return v1::FREEZE_MODE_UNSPECIFIED;
}

v1::Node toProto(const MotionNode& n) {
  v1::Node p;
  p.set_id(n.id);
  p.set_parent(n.parent);
  p.set_layer(n.layer);
  p.set_edge(toProto(n.edge));
  p.set_name(n.name);
  for (float c : n.color) p.add_color(c);
  *p.mutable_canonical_center() = toProto(n.canonicalCenter);
  *p.mutable_anchor() = toProto(n.anchor);
  p.set_gaussians(n.gaussians);
  return p;
}

MotionNode fromProto(const v1::Node& p) {
  MotionNode n;
  n.id = p.id();
  n.parent = p.parent();
  n.layer = p.layer();
  switch (p.edge()) {
    case v1::EDGE_TYPE_ROOT:
      n.edge = EdgeType::Root;
      break;
    case v1::EDGE_TYPE_UC:
      n.edge = EdgeType::Unconstrained;
      break;
    case v1::EDGE_TYPE_RC:
      n.edge = EdgeType::Rigid;
      break;
    case v1::EDGE_TYPE_NC:
      n.edge = EdgeType::NonRigid;
      break;
    default:
      throw std::invalid_argument("node " + std::to_string(p.id()) + " has an unknown edge type");
  }
  n.name = p.name();
  for (int k = 0; k < 3 && k < p.color_size(); ++k) n.color[k] = p.color(k);
  n.canonicalCenter = fromProto(p.canonical_center());
  n.anchor = fromProto(p.anchor());
  n.gaussians = p.gaussians();
  return n;
}

FrameFormat frameFormat(v1::FrameEncoding encoding, bool includeLocal) {
  FrameFormat f;
  const bool known = encoding == v1::FRAME_ENCODING_COMPACT || encoding == v1::FRAME_ENCODING_COMPACT_DELTA;
  f.encoding = known ? encoding : v1::FRAME_ENCODING_FLOAT;
  f.includeLocal = includeLocal;
  return f;
}

std::vector<Vec3> anchorsOf(const MotionTree& tree) {
  std::vector<Vec3> out;
  out.reserve(tree.size());
  for (const MotionNode& n : tree.nodes()) out.push_back(n.anchor);
  return out;
}

namespace {

// qw qx qy qz, then the vector: the float layout both transforms start with.
void putQuatVec(const Quat& q, const Vec3& v, float* o) {
  o[0] = static_cast<float>(q.w());
  o[1] = static_cast<float>(q.x());
  o[2] = static_cast<float>(q.y());
  o[3] = static_cast<float>(q.z());
  for (int k = 0; k < 3; ++k) o[4 + k] = static_cast<float>(v[k]);
}

void encodeLocal(const MotionFrame& frame, bool includeLocal, v1::MotionFrame* out) {
  if (!includeLocal) {
    out->clear_local();
    return;
  }
  thread_local std::vector<float> buf;
  const size_t n = frame.nodes.size();
  buf.resize(n * kLocalFloats);
  for (size_t i = 0; i < n; ++i) {
    const LocalMotion& l = frame.nodes[i].local;
    float* o = &buf[i * kLocalFloats];
    putQuatVec(l.R, l.P, o);
    for (int k = 0; k < 3; ++k) o[7 + k] = static_cast<float>(l.T[k]);
  }
  putBytes(buf.data(), buf.size(), out->mutable_local());
}

}  // namespace

void encodeFrame(const MotionFrame& frame, const FrameFormat& format, const std::vector<Vec3>& anchors,
                 v1::MotionFrame* out) {
  const size_t n = frame.nodes.size();
  out->set_time(frame.time);
  out->set_version(frame.version);
  out->set_node_count(static_cast<uint32_t>(n));
  out->clear_compact_delta();
  if (format.encoding != v1::FRAME_ENCODING_FLOAT && anchors.size() == n) {
    out->clear_global();
    compact::encode(frame, anchors, out->mutable_compact());
  } else {
    out->clear_compact();
    thread_local std::vector<float> buf;
    buf.resize(n * kGlobalFloats);
    for (size_t i = 0; i < n; ++i) {
      const Rigid& g = frame.nodes[i].global;
      putQuatVec(g.q, g.t, &buf[i * kGlobalFloats]);
    }
    putBytes(buf.data(), buf.size(), out->mutable_global());
  }
  encodeLocal(frame, format.includeLocal, out);
}

void encodeDeltaFrame(const MotionFrame& frame, bool includeLocal, const delta::Grid& grid, const delta::Codes& now,
                      const delta::Codes* against, v1::MotionFrame* out) {
  out->set_time(frame.time);
  out->set_version(frame.version);
  out->set_node_count(static_cast<uint32_t>(now.size()));
  out->clear_global();
  out->clear_compact();
  delta::encode(grid, now, against, out->mutable_compact_delta());
  encodeLocal(frame, includeLocal, out);
}

bool decodeFrame(const v1::MotionFrame& in, MotionFrame* out) {
  static const std::vector<Vec3> none;
  return decodeFrame(in, none, out);
}

bool decodeFrame(const v1::MotionFrame& in, const std::vector<Vec3>& anchors, MotionFrame* out) {
  FrameDecoder::Kept none, noneBefore;
  std::string error;
  return FrameDecoder::decode(in, anchors, none, noneBefore, out, &error);
}

bool FrameDecoder::decode(const v1::MotionFrame& in, MotionFrame* out, std::string* error) {
  return decode(in, anchors_, last_, before_, out, error);
}

bool FrameDecoder::decode(const v1::MotionFrame& in, const std::vector<Vec3>& anchors, Kept& last, Kept& before,
                          MotionFrame* out, std::string* error) {
  const size_t n = in.node_count();
  const int carriers = !in.global().empty() + !in.compact().empty() + !in.compact_delta().empty();
  const bool isFloat = in.compact().empty() && in.compact_delta().empty();
  // Sizes first: node_count comes from the peer, and must not size an allocation by itself.
  if (carriers > 1) {
    *error = "frame carries its transforms in more than one field";
    return false;
  }
  if (isFloat ? in.global().size() != n * kGlobalFloats * sizeof(float) : anchors.size() != n) {
    *error = isFloat ? "frame's global field does not hold " + std::to_string(n) + " nodes"
                     : "frame has " + std::to_string(n) + " nodes, the scene " + std::to_string(anchors.size());
    return false;
  }
  if (!in.local().empty() && in.local().size() != n * kLocalFloats * sizeof(float)) {
    *error = "frame's local field does not hold " + std::to_string(n) + " nodes";
    return false;
  }
  std::vector<float> g(isFloat ? n * kGlobalFloats : 0);
  MotionFrame compactFrame;
  delta::Grid grid;
  delta::Codes codes;
  if (!in.compact_delta().empty()) {
    const bool keyFrame = in.base_frame_id() == 0;
    if (!keyFrame && in.base_frame_id() != last.id) {
      *error = "delta frame " + std::to_string(in.frame_id()) + " is against frame " +
               std::to_string(in.base_frame_id()) + ", the last one here is " + std::to_string(last.id);
      return false;
    }
    const bool predicted = !keyFrame && in.prior_frame_id() != 0;
    if (predicted && (in.prior_frame_id() != before.id || !(before.grid == last.grid))) {
      *error = "delta frame " + std::to_string(in.frame_id()) + " moves on from frame " +
               std::to_string(in.prior_frame_id()) + ", the one before the last here is " + std::to_string(before.id);
      return false;
    }
    const delta::Codes against =
        keyFrame ? delta::Codes() : delta::predict(last.codes, predicted ? &before.codes : nullptr);
    if (!delta::decode(in.compact_delta(), n, keyFrame ? nullptr : &against, keyFrame ? nullptr : &last.grid, &grid,
                       &codes, error))
      return false;
    delta::toFrame(grid, codes, anchors, &compactFrame);
  } else if (!in.compact().empty()) {
    if (!compact::decode(in.compact(), anchors, &compactFrame, error)) return false;
  } else if (!getBytes(in.global(), g.size(), g.data())) {
    *error = "frame's global field is malformed";
    return false;
  }
  std::vector<float> l;
  const bool hasLocal = !in.local().empty();
  if (hasLocal) {
    l.resize(n * kLocalFloats);
    if (!getBytes(in.local(), l.size(), l.data())) {
      *error = "frame's local field is malformed";
      return false;
    }
  }
  out->time = in.time();
  out->version = in.version();
  out->nodes.assign(n, NodeFrame());
  for (size_t i = 0; i < n; ++i) {
    if (!isFloat) {
      out->nodes[i].global = compactFrame.nodes[i].global;
    } else {
      const float* o = &g[i * kGlobalFloats];
      out->nodes[i].global = {Quat(o[0], o[1], o[2], o[3]), Vec3(o[4], o[5], o[6])};
    }
    if (!hasLocal) continue;
    const float* p = &l[i * kLocalFloats];
    out->nodes[i].local = {Quat(p[0], p[1], p[2], p[3]), Vec3(p[4], p[5], p[6]), Vec3(p[7], p[8], p[9])};
  }
  if (!in.compact_delta().empty()) {
    before = std::move(last);
    last = {in.frame_id(), grid, std::move(codes)};  // id 0 (outside the rounds): no base for the next
  }
  return true;
}

void encodeState(const ControlState& s, double sceneTime, int64_t serverTimeUs, v1::ControlState* out) {
  out->Clear();
  out->set_version(s.version);
  for (size_t i = 0; i < s.nodes.size(); ++i) {
    const NodeControls& c = s.nodes[i];
    v1::NodeControl* n = out->add_nodes();
    n->set_node(static_cast<int32_t>(i));
    n->set_freeze(toProto(c.freeze));
    *n->mutable_offset_rot() = toProto(c.offsetRot);
    *n->mutable_offset_pivot() = toProto(c.offsetPivot);
    *n->mutable_offset_trans() = toProto(c.offsetTrans);
    n->set_scale_rot(c.scaleRot);
    n->set_scale_trans(c.scaleTrans);
    n->set_speed(c.warp.speed);
    n->set_delay(c.warp.delay);
    if (c.warp.hold) n->set_hold(*c.warp.hold);
    n->set_edited_by(c.editedBy);
  }
  v1::PlaybackState* p = out->mutable_playback();
  p->set_playing(s.playback.playing);
  p->set_speed(s.playback.speed);
  p->set_loop(s.playback.loop);
  p->set_time(sceneTime);
  p->set_server_time_us(serverTimeUs);
  p->set_edited_by(s.playback.editedBy);
  for (const Selection& sel : s.selections) {
    v1::Selection* o = out->add_selections();
    o->set_client(sel.client);
    o->set_layer(sel.layer);
    o->set_node(sel.node);
  }
}

ControlState decodeState(const v1::ControlState& in, double wall) {
  ControlState s;
  s.version = in.version();
  s.nodes.resize(in.nodes_size());
  for (const v1::NodeControl& n : in.nodes()) {
    if (n.node() < 0 || n.node() >= in.nodes_size()) continue;
    NodeControls& c = s.nodes[n.node()];
    c.freeze = n.freeze() == v1::FREEZE_MODE_REST   ? FreezeMode::Rest
               : n.freeze() == v1::FREEZE_MODE_HOLD ? FreezeMode::Hold
                                                    : FreezeMode::None;
    c.offsetRot = fromProto(n.offset_rot());
    c.offsetPivot = fromProto(n.offset_pivot());
    c.offsetTrans = fromProto(n.offset_trans());
    c.scaleRot = n.scale_rot();
    c.scaleTrans = n.scale_trans();
    c.warp.speed = n.speed();
    c.warp.delay = n.delay();
    if (n.has_hold()) c.warp.hold = n.hold();
    c.editedBy = n.edited_by();
  }
  s.playback.playing = in.playback().playing();
  s.playback.speed = in.playback().speed();
  s.playback.loop = in.playback().loop();
  s.playback.anchorTime = in.playback().time();
  s.playback.anchorWall = wall;
  s.playback.editedBy = in.playback().edited_by();
  for (const v1::Selection& sel : in.selections()) s.selections.push_back({sel.client(), sel.layer(), sel.node()});
  return s;
}

void encodeGaussians(const GaussianCloud& c, size_t first, size_t count, v1::GaussianBlock* out) {
  const int rest = c.restPerGaussian();
  out->set_first(first);
  out->set_count(static_cast<uint32_t>(count));
  out->set_sh_degree(c.shDegree);
  putBytes(&c.positions[3 * first], 3 * count, out->mutable_positions());
  putBytes(&c.fDc[3 * first], 3 * count, out->mutable_f_dc());
  if (rest) putBytes(&c.fRest[rest * first], rest * count, out->mutable_f_rest());
  putBytes(&c.opacity[first], count, out->mutable_opacity());
  putBytes(&c.scales[3 * first], 3 * count, out->mutable_scales());
  putBytes(&c.rotations[4 * first], 4 * count, out->mutable_rotations());
  putBytes(&c.nodeIds[first], count, out->mutable_node_ids());
}

bool decodeGaussians(const v1::GaussianBlock& b, GaussianCloud* c, std::string* error) {
  const size_t first = b.first(), count = b.count();
  if (static_cast<int>(b.sh_degree()) != c->shDegree || first + count > c->size()) {
    *error = "Gaussian block [" + std::to_string(first) + ", +" + std::to_string(count) + ") does not fit the scene";
    return false;
  }
  const int rest = c->restPerGaussian();
  const bool ok =
      getBytes(b.positions(), 3 * count, &c->positions[3 * first]) &&
      getBytes(b.f_dc(), 3 * count, &c->fDc[3 * first]) &&
      (rest == 0 || getBytes(b.f_rest(), rest * count, &c->fRest[rest * first])) &&
      getBytes(b.opacity(), count, &c->opacity[first]) && getBytes(b.scales(), 3 * count, &c->scales[3 * first]) &&
      getBytes(b.rotations(), 4 * count, &c->rotations[4 * first]) && getBytes(b.node_ids(), count, &c->nodeIds[first]);
  if (!ok) *error = "Gaussian block at " + std::to_string(first) + " has arrays of the wrong size";
  return ok;
}

}  // namespace mhg::wire
