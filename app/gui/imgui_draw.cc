#include "app/gui/imgui_draw.h"

#include <GL/gl.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstring>

#include <backends/imgui_impl_opengl3.h>

namespace spherecal {
namespace {

// The pixels (framebuffer, origin top left) the OpenGL 3 backend's scissor for `clip` covers:
// it truncates the rectangle's origin and size (imgui_impl_opengl3.cpp, RenderDrawData).
IntBox ScissorPixels(const ImVec4& clip, const ImDrawData& data, int fb_height) {
  const ImVec2 off = data.DisplayPos, scale = data.FramebufferScale;
  const float x0 = (clip.x - off.x) * scale.x, y0 = (clip.y - off.y) * scale.y;
  const float x1 = (clip.z - off.x) * scale.x, y1 = (clip.w - off.y) * scale.y;
  if (x1 <= x0 || y1 <= y0) return {};
  IntBox b;
  b.x0 = static_cast<int>(x0);
  b.x1 = b.x0 + static_cast<int>(x1 - x0);
  b.y1 = fb_height - static_cast<int>(static_cast<float>(fb_height) - y1);
  b.y0 = b.y1 - static_cast<int>(y1 - y0);
  return b;
}

// The clip rectangle for which the backend's scissor covers exactly `b`.
ImVec4 ClipFor(const IntBox& b, const ImDrawData& data) {
  const ImVec2 off = data.DisplayPos, scale = data.FramebufferScale;
  return {static_cast<float>(b.x0) / scale.x + off.x, static_cast<float>(b.y0) / scale.y + off.y,
          static_cast<float>(b.x1) / scale.x + off.x, static_cast<float>(b.y1) / scale.y + off.y};
}

int FramebufferWidth(const ImDrawData& d) {
  return static_cast<int>(d.DisplaySize.x * d.FramebufferScale.x);
}
int FramebufferHeight(const ImDrawData& d) {
  return static_cast<int>(d.DisplaySize.y * d.FramebufferScale.y);
}

IntBox Union(const IntBox& a, const IntBox& b) {
  if (a.empty()) return b;
  if (b.empty()) return a;
  return {std::min(a.x0, b.x0), std::min(a.y0, b.y0), std::max(a.x1, b.x1), std::max(a.y1, b.y1)};
}

static_assert(sizeof(ImDrawVert) == 2 * sizeof(ImVec2) + sizeof(ImU32),
              "ImDrawVert is compared byte by byte: it must have no padding");

// The triangles of `l` in drawing order; false (and none) when it has a callback.
bool Triangles(const ImDrawList& l, std::vector<ImGuiDamage::Triangle>* out) {
  out->clear();
  for (const ImDrawCmd& c : l.CmdBuffer) {
    if (c.UserCallback != nullptr) {
      out->clear();
      return false;
    }
    for (unsigned k = 0; k + 2 < c.ElemCount; k += 3) {
      ImGuiDamage::Triangle t;
      for (unsigned j = 0; j < 3; ++j) {
        t.v[j] = l.VtxBuffer[static_cast<int>(l.IdxBuffer[static_cast<int>(c.IdxOffset + k + j)] +
                                              c.VtxOffset)];
      }
      t.clip = c.ClipRect;
      t.texture = c.TextureId;
      out->push_back(t);
    }
  }
  return true;
}

// The pixels triangle `t` can draw: its bounding box grown by a pixel (a pixel is drawn when
// its centre is inside), within its scissor.
IntBox BoxOf(const ImGuiDamage::Triangle& t, const ImDrawData& data, int fb_height) {
  const ImVec2 off = data.DisplayPos, scale = data.FramebufferScale;
  float x0 = t.v[0].pos.x, y0 = t.v[0].pos.y, x1 = x0, y1 = y0;
  for (int j = 1; j < 3; ++j) {
    x0 = std::min(x0, t.v[j].pos.x);
    y0 = std::min(y0, t.v[j].pos.y);
    x1 = std::max(x1, t.v[j].pos.x);
    y1 = std::max(y1, t.v[j].pos.y);
  }
  const IntBox drawn = {static_cast<int>(std::floor((x0 - off.x) * scale.x)) - 1,
                        static_cast<int>(std::floor((y0 - off.y) * scale.y)) - 1,
                        static_cast<int>(std::ceil((x1 - off.x) * scale.x)) + 1,
                        static_cast<int>(std::ceil((y1 - off.y) * scale.y)) + 1};
  return drawn.Intersect(ScissorPixels(t.clip, data, fb_height));
}

// True when drawing `a` and `b` as one box costs no more than as two (see MergeNearbyBoxes):
// two boxes draw the pixels they cover (once each, made disjoint) and pay one more pass.
bool CheaperAsOne(const IntBox& a, const IntBox& b, long slack) {
  return Union(a, b).area() <= a.area() + b.area() - a.Intersect(b).area() + slack;
}

// Collects boxes in drawing order, each grown while that is cheaper than starting a new one:
// the triangles of a table's column come one after the other, so its changed cells make one
// box.
class BoxCollector {
 public:
  BoxCollector(std::vector<IntBox>* out, long slack) : out_(out), slack_(slack) {}
  ~BoxCollector() { Flush(); }
  void Add(const IntBox& b) {
    if (b.empty()) return;
    if (!box_.empty() && !CheaperAsOne(box_, b, slack_)) Flush();
    box_ = Union(box_, b);
  }

 private:
  void Flush() {
    if (!box_.empty()) out_->push_back(box_);
    box_ = {};
  }
  std::vector<IntBox>* out_;
  long slack_;
  IntBox box_;
};

// Adds to `damage` boxes holding every pixel that triangles `o` and `n` draw differently.
void AddDifferences(const std::vector<ImGuiDamage::Triangle>& o,
                    const std::vector<ImGuiDamage::Triangle>& n, const ImDrawData& data,
                    std::vector<IntBox>* damage) {
  const int fb_height = FramebufferHeight(data);
  size_t p = 0;
  while (p < o.size() && p < n.size() && o[p] == n[p]) ++p;
  size_t s = 0;
  while (s < o.size() - p && s < n.size() - p && o[o.size() - 1 - s] == n[n.size() - 1 - s]) {
    ++s;
  }
  BoxCollector boxes(damage, kDamageBoxSlack);
  if (o.size() == n.size()) {
    for (size_t k = p; k < o.size() - s; ++k) {
      if (o[k] == n[k]) continue;
      boxes.Add(Union(BoxOf(o[k], data, fb_height), BoxOf(n[k], data, fb_height)));
    }
    return;
  }
  // Triangles added or removed: all of both middles.
  for (size_t k = p; k < o.size() - s; ++k) boxes.Add(BoxOf(o[k], data, fb_height));
  BoxCollector more(damage, kDamageBoxSlack);
  for (size_t k = p; k < n.size() - s; ++k) more.Add(BoxOf(n[k], data, fb_height));
}

bool SameCommands(const ImVector<ImDrawCmd>& a, const std::vector<ImDrawCmd>& b) {
  if (static_cast<size_t>(a.Size) != b.size()) return false;
  for (size_t i = 0; i < b.size(); ++i) {
    const ImDrawCmd &x = a[static_cast<int>(i)], &y = b[i];
    if (x.ClipRect.x != y.ClipRect.x || x.ClipRect.y != y.ClipRect.y ||
        x.ClipRect.z != y.ClipRect.z || x.ClipRect.w != y.ClipRect.w ||
        x.TextureId != y.TextureId || x.VtxOffset != y.VtxOffset || x.IdxOffset != y.IdxOffset ||
        x.ElemCount != y.ElemCount || x.UserCallback != y.UserCallback ||
        x.UserCallbackData != y.UserCallbackData) {
      return false;
    }
  }
  return true;
}

template <typename T>
bool SameData(const ImVector<T>& a, const std::vector<T>& b) {
  return static_cast<size_t>(a.Size) == b.size() &&
         (b.empty() || std::memcmp(a.Data, b.data(), b.size() * sizeof(T)) == 0);
}

}  // namespace

void ClearWindowBackgrounds(const std::vector<PixelRect>& rects, const Rgb& color,
                            const ImDrawData& data, const std::vector<IntBox>* clip) {
  const float sx = data.FramebufferScale.x, sy = data.FramebufferScale.y;
  const int fb_width = FramebufferWidth(data);
  const int fb_height = FramebufferHeight(data);
  if (rects.empty() || fb_width <= 0 || fb_height <= 0) return;
  // ImGui floors a window's position and size; pixel i (centre i + 0.5) is then inside
  // [a, b) when i >= a - 0.5 and i < b - 0.5 (with a framebuffer scale, a and b need not be
  // whole).
  auto first = [](float a) { return static_cast<int>(std::ceil(a - 0.5f)); };
  const IntBox all = {0, 0, fb_width, fb_height};
  std::vector<IntBox> boxes;
  for (const PixelRect& r : rects) {
    const float x = std::floor(r.x) - data.DisplayPos.x, y = std::floor(r.y) - data.DisplayPos.y;
    const float w = std::floor(r.w), h = std::floor(r.h);
    const IntBox window =
        IntBox{first(x * sx), first(y * sy), first((x + w) * sx), first((y + h) * sy)}.Intersect(
            all);
    if (clip == nullptr) {
      boxes.push_back(window);
    } else {
      for (const IntBox& c : *clip) boxes.push_back(window.Intersect(c));
    }
  }
  GLfloat clear[4];
  glGetFloatv(GL_COLOR_CLEAR_VALUE, clear);
  glClearColor(static_cast<float>(color[0]), static_cast<float>(color[1]),
               static_cast<float>(color[2]), 1.0f);
  ForEachScissor(&boxes, fb_height, [] { glClear(GL_COLOR_BUFFER_BIT); });
  glClearColor(clear[0], clear[1], clear[2], clear[3]);
}

std::vector<IntBox> ImGuiDamage::Update(const ImDrawData& data) {
  const int w = FramebufferWidth(data), h = FramebufferHeight(data);
  std::vector<IntBox> damage;
  bool everything = lists_.empty() || w != width_ || h != height_;
  width_ = w;
  height_ = h;
  std::vector<List> now(static_cast<size_t>(std::max(0, data.CmdListsCount)));
  for (int i = 0; i < data.CmdListsCount; ++i) {
    const ImDrawList& l = *data.CmdLists[i];
    List& n = now[static_cast<size_t>(i)];
    const List* old =
        static_cast<size_t>(i) < lists_.size() ? &lists_[static_cast<size_t>(i)] : nullptr;
    const bool same = old != nullptr && old->id == &l && SameData(l.VtxBuffer, old->vtx) &&
                      SameData(l.IdxBuffer, old->idx) && SameCommands(l.CmdBuffer, old->cmd);
    if (same) {
      n = std::move(lists_[static_cast<size_t>(i)]);
      continue;
    }
    n.id = &l;
    n.vtx.assign(l.VtxBuffer.begin(), l.VtxBuffer.end());
    n.idx.assign(l.IdxBuffer.begin(), l.IdxBuffer.end());
    n.cmd.assign(l.CmdBuffer.begin(), l.CmdBuffer.end());
    n.callback = !Triangles(l, &n.triangles);
    // Every pixel the list draws; a callback could draw anything.
    if (n.callback) n.box = {0, 0, w, h};
    for (const Triangle& t : n.triangles) n.box = Union(n.box, BoxOf(t, data, h));
    if (n.callback || (old != nullptr && old->callback)) {
      everything = true;
    } else if (old != nullptr && old->id == &l) {
      AddDifferences(old->triangles, n.triangles, data, &damage);
    } else {
      if (old != nullptr && !old->box.empty()) damage.push_back(old->box);
      if (!n.box.empty()) damage.push_back(n.box);
    }
  }
  for (size_t i = now.size(); i < lists_.size(); ++i) {
    if (!lists_[i].box.empty()) damage.push_back(lists_[i].box);
  }
  lists_ = std::move(now);
  if (everything) damage = {{0, 0, w, h}};
  return damage;
}

bool ImGuiDamage::Triangle::operator==(const Triangle& o) const {
  // Bit for bit: the same bits draw the same pixels; a -0 for a 0 only costs a redraw.
  // NOLINTNEXTLINE(bugprone-suspicious-memory-comparison)
  return std::memcmp(v, o.v, sizeof v) == 0 && clip.x == o.clip.x && clip.y == o.clip.y &&
         clip.z == o.clip.z && clip.w == o.clip.w && texture == o.texture;
}

void MergeNearbyBoxes(std::vector<IntBox>* boxes, long slack) {
  std::vector<IntBox>& b = *boxes;
  b.erase(std::remove_if(b.begin(), b.end(), [](const IntBox& x) { return x.empty(); }), b.end());
  if (b.size() > kMaxDamageBoxes) {  // Scattered changes: not worth sorting out box by box.
    IntBox all;
    for (const IntBox& x : b) all = Union(all, x);
    b.assign(1, all);
    return;
  }
  for (bool merged = true; merged;) {
    merged = false;
    for (size_t i = 0; i < b.size(); ++i) {
      for (size_t j = i + 1; j < b.size(); ++j) {
        if (!CheaperAsOne(b[i], b[j], slack)) continue;
        b[i] = Union(b[i], b[j]);
        b.erase(b.begin() + static_cast<std::ptrdiff_t>(j));
        j = i;  // b[i] grew: compare it with the others again.
        merged = true;
      }
    }
  }
}

void MakeDisjoint(std::vector<IntBox>* boxes) {
  std::vector<IntBox> out, pieces, next;
  for (const IntBox& box : *boxes) {
    pieces.assign(1, box);
    // Each box less what the boxes before it cover: up to four bands around the overlap.
    for (const IntBox& o : out) {
      next.clear();
      for (const IntBox& p : pieces) {
        const IntBox i = p.Intersect(o);
        if (i.empty()) {
          next.push_back(p);
          continue;
        }
        next.push_back({p.x0, p.y0, p.x1, i.y0});  // Above.
        next.push_back({p.x0, i.y1, p.x1, p.y1});  // Below.
        next.push_back({p.x0, i.y0, i.x0, i.y1});  // Left.
        next.push_back({i.x1, i.y0, p.x1, i.y1});  // Right.
      }
      pieces.clear();
      for (const IntBox& p : next) {
        if (!p.empty()) pieces.push_back(p);
      }
    }
    out.insert(out.end(), pieces.begin(), pieces.end());
  }
  *boxes = std::move(out);
}

void RenderDrawLists(const ImDrawData& data, int first, int count, const std::vector<IntBox>* clip,
                     const ImGuiDamage* damage) {
  if (count <= 0) return;
  ImDrawData part = data;
  part.CmdLists = data.CmdLists + first;
  part.CmdListsCount = count;
  if (clip == nullptr) {
    ImGui_ImplOpenGL3_RenderDrawData(&part);
    return;
  }
  const int fb_height = FramebufferHeight(data);
  // Each command once for each box it draws in, scissored to it: the boxes are disjoint, so
  // every pixel still sees the commands in their order. The lists' own commands are swapped
  // out for these while the backend draws.
  std::vector<ImDrawList*> lists;
  // Reserved: ImVector has no move constructor, and growing would copy every list.
  std::vector<ImVector<ImDrawCmd>> cmds;
  cmds.reserve(static_cast<size_t>(count));
  for (int i = first; i < first + count; ++i) {
    ImDrawList* l = data.CmdLists[i];
    ImVector<ImDrawCmd> split;
    for (const IntBox& b : *clip) {
      if (damage != nullptr && damage->box(i).Intersect(b).empty()) continue;
      for (const ImDrawCmd& c : l->CmdBuffer) {
        const IntBox s = ScissorPixels(c.ClipRect, data, fb_height).Intersect(b);
        if (s.empty()) continue;
        split.push_back(c);
        split.back().ClipRect = ClipFor(s, data);
      }
    }
    if (split.empty()) continue;
    lists.push_back(l);
    cmds.emplace_back();
    cmds.back().swap(split);
  }
  if (lists.empty()) return;
  for (size_t k = 0; k < lists.size(); ++k) lists[k]->CmdBuffer.swap(cmds[k]);
  part.CmdLists = lists.data();
  part.CmdListsCount = static_cast<int>(lists.size());
  ImGui_ImplOpenGL3_RenderDrawData(&part);
  for (size_t k = 0; k < lists.size(); ++k) lists[k]->CmdBuffer.swap(cmds[k]);
}

}  // namespace spherecal
