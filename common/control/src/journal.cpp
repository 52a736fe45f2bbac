#include "mhg/control/journal.h"

#include <fcntl.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "mhg/control/command_text.h"

namespace mhg {
namespace {

std::string hex(const std::string& s) {
  if (s.empty()) return "-";
  static const char* digits = "0123456789abcdef";
  std::string out;
  for (unsigned char c : s) {
    out += digits[c >> 4];
    out += digits[c & 15];
  }
  return out;
}

bool unhex(const std::string& s, std::string* out) {
  out->clear();
  if (s == "-") return true;
  if (s.size() % 2) return false;
  for (size_t i = 0; i < s.size(); i += 2) {
    int v = 0;
    for (int k = 0; k < 2; ++k) {
      const char c = s[i + k];
      const int d = c >= '0' && c <= '9' ? c - '0' : c >= 'a' && c <= 'f' ? c - 'a' + 10 : -1;
      if (d < 0) return false;
      v = 16 * v + d;
    }
    *out += static_cast<char>(v);
  }
  return true;
}

// SENDER is the select's client name, then ":" and the author's name when there is one.
std::string record(uint64_t version, double wall, const std::string& client, const std::string& author,
                   const Command& command) {
  char head[96];
  std::snprintf(head, sizeof head, "%llu %.17g ", static_cast<unsigned long long>(version), wall);  // exact
  return head + hex(client) + (author.empty() ? "" : ":" + hex(author)) + " " + commandText(command);
}

std::string clientOf(const Command& command) {
  const auto* select = std::get_if<SelectCommand>(&command);
  return select ? select->client : std::string();
}

bool writeAll(int fd, const std::string& text) {
  size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<size_t>(n);
  }
  return true;
}

std::string withCrc(const std::string& body) {
  char crc[16];
  std::snprintf(crc, sizeof crc, "%08x ", crc32(body));
  return crc + body + "\n";
}

void put(std::ostringstream& o, double v) {
  char t[40];
  std::snprintf(t, sizeof t, " %.17g", v);
  o << t;
}
void put(std::ostringstream& o, const Vec3& v) {
  for (int i = 0; i < 3; ++i) put(o, v[i]);
}
void put(std::ostringstream& o, const Quat& q) {
  put(o, q.w());
  put(o, q.x());
  put(o, q.y());
  put(o, q.z());
}
bool get(std::istringstream& in, double* v) { return static_cast<bool>(in >> *v); }
bool get(std::istringstream& in, Vec3* v) { return get(in, &(*v)[0]) && get(in, &(*v)[1]) && get(in, &(*v)[2]); }
bool get(std::istringstream& in, Quat* q) {
  double w, x, y, z;
  if (!(get(in, &w) && get(in, &x) && get(in, &y) && get(in, &z))) return false;
  *q = Quat(w, x, y, z);
  return true;
}

}  // namespace

std::string snapshotText(const ControlState& s) {
  std::ostringstream o;
  o << "snapshot " << s.version << " playback " << s.playback.playing << " " << s.playback.loop;
  put(o, s.playback.speed);
  put(o, s.playback.anchorTime);
  put(o, s.playback.anchorWall);
  o << " selections " << s.selections.size();
  for (const Selection& sel : s.selections) o << " " << hex(sel.client) << " " << sel.layer << " " << sel.node;
  o << " nodes " << s.nodes.size();
  bool edited = !s.playback.editedBy.empty();
  for (const NodeControls& n : s.nodes) {
    edited |= !n.editedBy.empty();
    o << " " << static_cast<int>(n.freeze);
    put(o, n.held.R);
    put(o, n.held.center);
    put(o, n.held.T);
    put(o, n.held.perturbation);
    put(o, n.offsetRot);
    put(o, n.offsetPivot);
    put(o, n.offsetTrans);
    put(o, n.scaleRot);
    put(o, n.scaleTrans);
    put(o, n.warp.speed);
    put(o, n.warp.delay);
    o << " " << n.warp.hold.has_value();
    put(o, n.warp.hold.value_or(0.0));
  }
  // Who made the edits, when anyone is known: the playback's, then each node's.
  if (edited) {
    o << " editors " << hex(s.playback.editedBy);
    for (const NodeControls& n : s.nodes) o << " " << hex(n.editedBy);
  }
  return o.str();
}

bool parseSnapshot(const std::string& text, ControlState* out) {
  std::istringstream in(text);
  std::string word;
  ControlState s;
  int playing = 0, loop = 0;
  size_t count = 0;
  if (!(in >> word) || word != "snapshot" || !(in >> s.version >> word) || word != "playback") return false;
  if (!(in >> playing >> loop) || !get(in, &s.playback.speed) || !get(in, &s.playback.anchorTime) ||
      !get(in, &s.playback.anchorWall))
    return false;
  s.playback.playing = playing != 0;
  s.playback.loop = loop != 0;
  if (!(in >> word >> count) || word != "selections" || count > 100000) return false;
  for (size_t i = 0; i < count; ++i) {
    std::string clientHex;
    Selection sel;
    if (!(in >> clientHex >> sel.layer >> sel.node) || !unhex(clientHex, &sel.client)) return false;
    s.selections.push_back(sel);
  }
  if (!(in >> word >> count) || word != "nodes" || count > 1000000) return false;
  s.nodes.resize(count);
  for (NodeControls& n : s.nodes) {
    int freeze = 0, hasHold = 0;
    double hold = 0;
    if (!(in >> freeze) || freeze < 0 || freeze > 2) return false;
    n.freeze = static_cast<FreezeMode>(freeze);
    if (!(get(in, &n.held.R) && get(in, &n.held.center) && get(in, &n.held.T) && get(in, &n.held.perturbation) &&
          get(in, &n.offsetRot) && get(in, &n.offsetPivot) && get(in, &n.offsetTrans) && get(in, &n.scaleRot) &&
          get(in, &n.scaleTrans) && get(in, &n.warp.speed) && get(in, &n.warp.delay) && (in >> hasHold) &&
          get(in, &hold)))
      return false;
    if (hasHold) n.warp.hold = hold;
  }
  if (in >> word) {
    if (word != "editors") return false;
    std::string who;
    if (!(in >> who) || !unhex(who, &s.playback.editedBy)) return false;
    for (NodeControls& n : s.nodes)
      if (!(in >> who) || !unhex(who, &n.editedBy)) return false;
    if (in >> word) return false;  // nothing may follow
  }
  *out = std::move(s);
  return true;
}

uint32_t crc32(const std::string& text) {
  static const std::array<uint32_t, 256> table = [] {
    std::array<uint32_t, 256> t{};
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = c & 1 ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  uint32_t c = 0xFFFFFFFFu;
  for (unsigned char b : text) c = table[(c ^ b) & 0xFF] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

std::string JournalIdentity::header() const {
  return "mhg-journal 1 scene=" + hex(scene) + " gaussians=" + std::to_string(gaussians) + " nodes=" + std::to_string(nodes);
}

Journal::Journal(std::string path, const JournalIdentity& identity, MotionController& controller, const Warn& warn,
                 size_t compactAfter)
    : path_(std::move(path)), header_(identity.header()), controller_(controller), warn_(warn), compactAfter_(compactAfter) {
  auto fail = [&](const std::string& what) { throw std::runtime_error("journal " + path_ + ": " + what); };
  std::string text;
  if (std::filesystem::exists(path_)) {
    std::ifstream in(path_, std::ios::binary);
    if (!in) fail("cannot be read");
    std::stringstream ss;
    ss << in.rdbuf();
    text = ss.str();
  }
  size_t good = 0;  // bytes of whole, valid records (and the header)
  if (!text.empty()) {
    const size_t headerEnd = text.find('\n');
    const std::string header = text.substr(0, headerEnd);
    if (header != identity.header()) {
      std::istringstream h(header);
      std::string magic, version, scene;
      h >> magic >> version >> scene;
      std::string name;
      if (magic != "mhg-journal") fail("is not an mhg journal");
      if (scene.rfind("scene=", 0) == 0 && unhex(scene.substr(6), &name)) {
        const size_t sizes = header.find("gaussians=");
        fail("belongs to another model: scene '" + name + "' (" +
             (sizes == std::string::npos ? std::string("sizes missing") : header.substr(sizes)) + "), not '" +
             identity.scene + "' (gaussians=" + std::to_string(identity.gaussians) +
             " nodes=" + std::to_string(identity.nodes) + ")");
      }
      fail("has a header this server does not read: " + header);
    }
    if (headerEnd == std::string::npos) fail("its header line is cut off");
    good = headerEnd + 1;
    size_t line = 1;
    while (good < text.size()) {
      ++line;
      const size_t end = text.find('\n', good);
      const bool last = end == std::string::npos || end + 1 >= text.size();
      const std::string rec = text.substr(good, end == std::string::npos ? std::string::npos : end - good);
      const size_t space = rec.find(' ');
      unsigned long crc = 0;
      bool valid = end != std::string::npos && space != std::string::npos;
      if (valid) {
        const std::string crcText = rec.substr(0, space);  // `stop` points into it
        char* stop = nullptr;
        crc = std::strtoul(crcText.c_str(), &stop, 16);
        valid = stop && *stop == '\0' && crc == crc32(rec.substr(space + 1));
      }
      if (!valid) {
        // A crash mid-write leaves a torn last record; one before the last is damage.
        if (!last) fail("record at line " + std::to_string(line) + " is damaged (its checksum does not match)");
        if (warn) warn("journal " + path_ + ": dropped a torn last record at line " + std::to_string(line));
        break;
      }
      if (rec.compare(space + 1, 9, "snapshot ") == 0) {
        // Only a compaction writes one, right after the header.
        ControlState snap;
        if (line != 2) fail("record at line " + std::to_string(line) + " is a snapshot after other records");
        if (!parseSnapshot(rec.substr(space + 1), &snap) || !controller_.restore(snap))
          fail("the snapshot at line 2 does not fit this model");
        ++replayed_;
        sinceSnapshot_ = 0;
        good = end + 1;
        continue;
      }
      std::istringstream fields(rec.substr(space + 1));
      unsigned long long version = 0;
      double wall = 0;
      std::string sender, clientHex, authorHex, client, author;
      fields >> version >> wall >> sender;
      const size_t colon = sender.find(':');
      clientHex = sender.substr(0, colon);
      authorHex = colon == std::string::npos ? "-" : sender.substr(colon + 1);
      std::string words;
      std::getline(fields, words);
      if (!fields.eof() && fields.fail()) fail("record at line " + std::to_string(line) + " cannot be read");
      if (!unhex(clientHex, &client) || !unhex(authorHex, &author))
        fail("record at line " + std::to_string(line) + " has a bad client name");
      Command command;
      try {
        command = parseCommand(splitWords(words), client);
      } catch (const std::invalid_argument& e) {
        fail("record at line " + std::to_string(line) + ": " + e.what());
      }
      const CommandResult r = controller_.applyAt(command, wall, author);
      if (!r.ok) fail("record at line " + std::to_string(line) + " does not replay: " + r.error);
      if (r.version != version)
        fail("record at line " + std::to_string(line) + " replays to version " + std::to_string(r.version) +
             ", not " + std::to_string(version));
      ++replayed_;
      ++sinceSnapshot_;
      good = end + 1;
    }
    if (good < text.size()) std::filesystem::resize_file(path_, good);
  }
  fd_ = ::open(path_.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) fail(std::string("cannot be written: ") + std::strerror(errno));
  if (text.empty() && (!writeAll(fd_, identity.header() + "\n") || ::fdatasync(fd_) != 0)) {
    ::close(fd_);
    fail(std::string("cannot be written: ") + std::strerror(errno));
  }
  controller_.setRecorder(
      [this](const Command& c, double wall, uint64_t version, const std::string& author) {
        return append(c, wall, version, author);
      });
}

Journal::~Journal() {
  controller_.setRecorder(nullptr);
  if (fd_ >= 0) ::close(fd_);
}

std::string Journal::append(const Command& command, double wall, uint64_t version, const std::string& author) {
  // The state before this edit is the published one: a snapshot of it, then the edit.
  if (compactAfter_ && sinceSnapshot_ >= compactAfter_ && !compact() && warn_)
    warn_("journal " + path_ + ": compaction failed (" + std::strerror(errno) + "); the journal goes on growing");
  // Flushed before the command is acknowledged; a failed write refuses the command.
  if (!writeAll(fd_, withCrc(record(version, wall, clientOf(command), author, command))) || ::fdatasync(fd_) != 0)
    return "the edit was not applied: cannot write the journal " + path_ + ": " + std::strerror(errno);
  ++sinceSnapshot_;
  return {};
}

bool Journal::compact() {
  // A whole new file beside the old, flushed, then renamed over it: a crash leaves one or
  // the other, never a mix.
  const std::string next = path_ + ".compacting";
  // The descriptor appends to the new file under its new name after the rename.
  const int fd = ::open(next.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) return false;
  const bool written = writeAll(fd, header_ + "\n" + withCrc(snapshotText(*controller_.state()))) && ::fdatasync(fd) == 0;
  if (!written || ::rename(next.c_str(), path_.c_str()) != 0) {
    ::close(fd);
    ::unlink(next.c_str());
    return false;
  }
  const std::string folder = std::filesystem::path(path_).parent_path().string();
  const int dir = ::open(folder.empty() ? "." : folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir >= 0) {
    ::fsync(dir);  // the rename itself
    ::close(dir);
  }
  ::close(fd_);
  fd_ = fd;
  sinceSnapshot_ = 0;
  ++compactions_;
  return true;
}

}  // namespace mhg
