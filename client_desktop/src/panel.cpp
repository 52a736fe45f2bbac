#include "panel.h"

#include <imgui.h>

#include <cmath>

namespace mhg::desktop {
namespace {


ImVec4 colorOf(const MotionNode& n) { return ImVec4(n.color[0], n.color[1], n.color[2], 1.0f); }

bool dragVec3(const char* label, const Vec3& value, float speed, Vec3* out) {
  float v[3] = {float(value.x()), float(value.y()), float(value.z())};
  if (!ImGui::DragFloat3(label, v, speed, 0.0f, 0.0f, "%.3f")) return false;
  *out = Vec3(v[0], v[1], v[2]);
  return true;
}

}  // namespace

void Panel::send(Viewer& viewer, const Command& command) {
  const CommandResult r = viewer.session().send(command);
  error_ = r.ok ? std::string() : r.error;
}

void Panel::select(Viewer& viewer, UiState& ui, int node) {
  const auto scene = viewer.scene();
  if (!scene) return;
  send(viewer, SelectCommand{viewer.session().options().client, ui.layer, viewer::nodeOnLayer(scene->tree, node, ui.layer)});
}

void Panel::draw(Viewer& viewer, UiState& ui, const PanelStats& stats) {
  // A selection made elsewhere (a script, another tool under this client's name) moves the
  // click layer with it.
  const Selection sel = viewer.selection();
  if (sel.layer != seenLayer_ || sel.node != seenNode_) {
    ui.layer = sel.layer;
    seenLayer_ = sel.layer;
    seenNode_ = sel.node;
  }
  if (!ui.showPanel) return;
  ImGui::SetNextWindowPos(ImVec2(10, 10), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSize(ImVec2(440, 660), ImGuiCond_FirstUseEver);
  ImGui::Begin("mhg");
  drawConnection(viewer);
  if (viewer.scene()) {
    if (ImGui::CollapsingHeader("Hierarchy", ImGuiTreeNodeFlags_DefaultOpen)) drawHierarchy(viewer, ui);
    const int selected = viewer.selection().node;
    if (selected >= 0 && ImGui::CollapsingHeader("Selected node", ImGuiTreeNodeFlags_DefaultOpen))
      drawNodeControls(viewer, selected);
    if (ImGui::CollapsingHeader("Playback", ImGuiTreeNodeFlags_DefaultOpen)) drawPlayback(viewer);
  }
  if (ImGui::CollapsingHeader("View", ImGuiTreeNodeFlags_DefaultOpen)) drawView(ui);
  if (ImGui::CollapsingHeader("Stats", ImGuiTreeNodeFlags_DefaultOpen)) drawStats(viewer, stats);
  if (!error_.empty()) {
    ImGui::Separator();
    ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1.0f, 0.4f, 0.35f, 1.0f));
    ImGui::TextWrapped("server refused: %s", error_.c_str());
    ImGui::PopStyleColor();
  }
  ImGui::End();
}

void Panel::drawConnection(Viewer& viewer) {
  const net::SessionStatus s = viewer.session().status();
  const ImVec4 color = s.link == net::Link::Live      ? ImVec4(0.4f, 0.9f, 0.4f, 1)
                       : s.link == net::Link::Offline ? ImVec4(1.0f, 0.45f, 0.35f, 1)
                                                      : ImVec4(1.0f, 0.85f, 0.3f, 1);
  ImGui::TextColored(color, "%s", net::linkName(s.link));
  ImGui::SameLine();
  ImGui::TextWrapped("%s", s.message.c_str());
  if (s.link == net::Link::Downloading) ImGui::ProgressBar(static_cast<float>(s.progress));
  if (s.link == net::Link::Offline && s.retryIn > 0) ImGui::Text("next attempt in %.1f s", s.retryIn);
}

void Panel::drawHierarchy(Viewer& viewer, UiState& ui) {
  const auto scene = viewer.scene();
  const int layers = std::max(1, scene->tree.layerCount());
  ImGui::Text("%s: %zu Gaussians, %d nodes, %d layers", scene->name.c_str(), scene->cloud.size(), scene->tree.size(),
              layers);
  ui.layer = std::clamp(ui.layer, 0, layers - 1);
  if (ImGui::SliderInt("click layer", &ui.layer, 0, layers - 1)) send(viewer, SelectCommand{viewer.session().options().client, ui.layer, -1});
  const int selected = viewer.selection().node;
  if (ImGui::Button("clear selection")) send(viewer, SelectCommand{viewer.session().options().client, ui.layer, -1});
  ImGui::BeginChild("tree", ImVec2(0, 180), true);
  if (scene->tree.size() > 0) drawTreeNode(viewer, ui, 0, selected);
  ImGui::EndChild();
}

void Panel::drawTreeNode(Viewer& viewer, UiState& ui, int id, int selected) {
  const auto scene = viewer.scene();
  const MotionNode& n = scene->tree.node(id);
  const auto& children = scene->tree.children(id);
  ImGuiTreeNodeFlags flags = ImGuiTreeNodeFlags_OpenOnArrow | ImGuiTreeNodeFlags_DefaultOpen |
                             ImGuiTreeNodeFlags_SpanAvailWidth;
  if (children.empty()) flags |= ImGuiTreeNodeFlags_Leaf;
  if (id == selected) flags |= ImGuiTreeNodeFlags_Selected;
  ImGui::ColorButton(("##c" + std::to_string(id)).c_str(), colorOf(n), ImGuiColorEditFlags_NoTooltip, ImVec2(12, 12));
  ImGui::SameLine();
  const bool open = ImGui::TreeNodeEx(reinterpret_cast<void*>(static_cast<intptr_t>(id)), flags, "%d %s  [%s, layer %d]", id,
                                      n.name.c_str(), edgeTypeName(n.edge), n.layer);
  if (ImGui::IsItemClicked() && !ImGui::IsItemToggledOpen()) {
    ui.layer = n.layer;
    send(viewer, SelectCommand{viewer.session().options().client, n.layer, id});
  }
  if (open) {
    for (int c : children) drawTreeNode(viewer, ui, c, selected);
    ImGui::TreePop();
  }
}

void Panel::drawNodeControls(Viewer& viewer, int node) {
  const auto& state = viewer.state();
  if (!state || node >= static_cast<int>(state->nodes.size())) return;
  const NodeControls& c = state->nodes[node];
  const MotionNode& n = viewer.scene()->tree.node(node);
  ImGui::ColorButton("##sel", colorOf(n), ImGuiColorEditFlags_NoTooltip, ImVec2(12, 12));
  ImGui::SameLine();
  ImGui::Text("node %d %s (%s)", node, n.name.c_str(), edgeTypeName(n.edge));

  int freeze = static_cast<int>(c.freeze);
  ImGui::Text("freeze");
  ImGui::SameLine();
  bool changed = ImGui::RadioButton("off", &freeze, static_cast<int>(FreezeMode::None));
  ImGui::SameLine();
  changed |= ImGui::RadioButton("rest", &freeze, static_cast<int>(FreezeMode::Rest));
  ImGui::SameLine();
  changed |= ImGui::RadioButton("hold", &freeze, static_cast<int>(FreezeMode::Hold));
  if (changed) send(viewer, FreezeCommand{node, static_cast<FreezeMode>(freeze)});

  const double extent = (viewer.scene()->boundsMax - viewer.scene()->boundsMin).norm();
  const float step = static_cast<float>(std::max(extent, 1e-3) * 0.002);
  Vec3 v;
  OffsetCommand offset;
  offset.node = node;
  if (dragVec3("offset rot", c.offsetRot, 0.005f, &v)) offset.rot = v;
  if (dragVec3("offset pivot", c.offsetPivot, step, &v)) offset.pivot = v;
  if (dragVec3("offset trans", c.offsetTrans, step, &v)) offset.trans = v;
  if (offset.rot || offset.pivot || offset.trans) send(viewer, offset);

  float scaleRot = static_cast<float>(c.scaleRot), scaleTrans = static_cast<float>(c.scaleTrans);
  if (ImGui::SliderFloat("scale rot", &scaleRot, -2.0f, 3.0f)) send(viewer, ScaleCommand{node, scaleRot, std::nullopt});
  if (ImGui::SliderFloat("scale trans", &scaleTrans, -2.0f, 3.0f)) send(viewer, ScaleCommand{node, std::nullopt, scaleTrans});

  float speed = static_cast<float>(c.warp.speed), delay = static_cast<float>(c.warp.delay);
  if (ImGui::SliderFloat("speed", &speed, -3.0f, 3.0f)) send(viewer, TimeWarpCommand{node, speed, std::nullopt, std::nullopt, false});
  if (ImGui::SliderFloat("delay", &delay, -1.0f, 1.0f)) send(viewer, TimeWarpCommand{node, std::nullopt, delay, std::nullopt, false});
  bool hold = c.warp.hold.has_value();
  float holdTime = static_cast<float>(c.warp.hold.value_or(viewer.hasFrame() ? viewer.frame().time : 0.0));
  if (ImGui::Checkbox("hold time", &hold))
    send(viewer, hold ? TimeWarpCommand{node, std::nullopt, std::nullopt, holdTime, false}
                      : TimeWarpCommand{node, std::nullopt, std::nullopt, std::nullopt, true});
  if (hold) {
    ImGui::SameLine();
    if (ImGui::SliderFloat("##hold", &holdTime, 0.0f, 1.0f)) send(viewer, TimeWarpCommand{node, std::nullopt, std::nullopt, holdTime, false});
  }
  if (ImGui::Button("reset node")) send(viewer, ResetCommand{node});
  ImGui::SameLine();
  if (ImGui::Button("reset all")) send(viewer, ResetCommand{-1});
}

void Panel::drawPlayback(Viewer& viewer) {
  const auto& state = viewer.state();
  if (!state) return;
  using K = PlaybackCommand::Kind;
  const Playback& p = state->playback;
  if (ImGui::Button(p.playing ? "pause" : "play")) send(viewer, PlaybackCommand{p.playing ? K::Pause : K::Play, 0.0});
  ImGui::SameLine();
  bool loop = p.loop;
  if (ImGui::Checkbox("loop", &loop)) send(viewer, PlaybackCommand{K::Loop, loop ? 1.0 : 0.0});
  float t = viewer.hasFrame() ? static_cast<float>(viewer.frame().time) : 0.0f;
  if (ImGui::SliderFloat("time", &t, 0.0f, 1.0f, "%.3f")) send(viewer, PlaybackCommand{K::Seek, t});
  float speed = static_cast<float>(p.speed);
  if (ImGui::SliderFloat("play speed", &speed, -3.0f, 3.0f)) send(viewer, PlaybackCommand{K::Speed, speed});
}

void Panel::drawView(UiState& ui) {
  ImGui::Checkbox("colour by node (C)", &ui.colorByNode);
  ImGui::SameLine();
  ImGui::Checkbox("highlight", &ui.highlight);
  ImGui::ColorEdit3("background", ui.background.data(), ImGuiColorEditFlags_NoInputs);
  ImGui::SameLine();
  if (ImGui::Button("frame scene (F)")) ui.frameScene = true;
  ImGui::SameLine();
  if (ImGui::Button("screenshot (S)")) ui.screenshot = true;
  ImGui::TextDisabled("drag: orbit  right/shift-drag: pan  wheel: zoom  click: select");
}

void Panel::drawStats(Viewer& viewer, const PanelStats& stats) {
  const net::StreamStats s = viewer.session().stats();
  ImGui::Text("%.1f fps drawn on %s", stats.fps, stats.device.c_str());
  ImGui::Text("GPU: transform %.2f  project %.2f  sort %.2f  raster %.2f ms", stats.gpu.transform, stats.gpu.project,
              stats.gpu.sort, stats.gpu.raster);
  ImGui::Text("stream: %.0f frames/s, %.1f KB/s, latency %.1f ms", s.fps, s.bytesPerSecond / 1024.0, s.latencyMs);
  ImGui::Text("frames %llu (dropped %llu), state version %llu", static_cast<unsigned long long>(s.frames),
              static_cast<unsigned long long>(s.dropped),
              static_cast<unsigned long long>(viewer.state() ? viewer.state()->version : 0));
}

}  // namespace mhg::desktop
