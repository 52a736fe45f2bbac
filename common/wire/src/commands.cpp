#include "mhg/wire/commands.h"

#include <cctype>
#include <iterator>
#include <stdexcept>

#include "mhg/control/command_table.h"
#include "mhg/wire/convert.h"

namespace mhg::wire {
namespace {

namespace pb = google::protobuf;

const pb::FieldDescriptor& fieldOf(const pb::Message& m, const Field& f) {
  const pb::FieldDescriptor* fd = m.GetDescriptor()->FindFieldByName(f.wireName());
  // The table and motion.proto disagreeing is a build defect, caught by the wire tests.
  if (!fd) throw std::logic_error(m.GetDescriptor()->name() + " has no field " + f.wireName());
  return *fd;
}

// The enum value of `fd` for a choice word: FREEZE_MODE_HOLD for "hold".
bool sameChoice(const std::string& enumName, const char* word) {
  std::string suffix = "_";
  for (const char* p = word; *p; ++p) suffix += static_cast<char>(std::toupper(static_cast<unsigned char>(*p)));
  return enumName.size() > suffix.size() &&
         enumName.compare(enumName.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// A field with presence left unset stands for "none" (-1) where the table allows it.
bool isNone(int v, const Field& f) { return v == -1 && f.lo == -1; }

struct Encoder {
  explicit Encoder(pb::Message& message) : m(message), r(*message.GetReflection()) {}
  pb::Message& m;
  const pb::Reflection& r;

  void node(int& v, const Field& f) {
    const pb::FieldDescriptor& fd = fieldOf(m, f);
    if (!(fd.has_presence() && isNone(v, f))) r.SetInt32(&m, &fd, v);
  }
  void layer(int& v, const Field& f) { r.SetInt32(&m, &fieldOf(m, f), v); }
  void client(std::string& v, const Field& f) { r.SetString(&m, &fieldOf(m, f), v); }
  template <size_t N>
  void choice(FreezeMode& v, const Field& f, const char* const (&names)[N]) {
    const pb::FieldDescriptor& fd = fieldOf(m, f);
    for (int i = 0; i < fd.enum_type()->value_count(); ++i)
      if (sameChoice(fd.enum_type()->value(i)->name(), names[static_cast<size_t>(v)]))
        r.SetEnumValue(&m, &fd, fd.enum_type()->value(i)->number());
  }
  void number(std::optional<double>& v, const Field& f) {
    if (v) r.SetDouble(&m, &fieldOf(m, f), *v);
  }
  void vector(std::optional<Vec3>& v, const Field& f) {
    if (v) static_cast<v1::Vec3&>(*r.MutableMessage(&m, &fieldOf(m, f))) = toProto(*v);
  }
  void flag(bool& v, const Field& f) { r.SetBool(&m, &fieldOf(m, f), v); }
  template <size_t N>
  void oneOf(PlaybackCommand& c, const fields::Action (&actions)[N]) {
    for (const fields::Action& a : actions) {
      if (a.kind != c.kind) continue;
      const pb::FieldDescriptor& fd = fieldOf(m, a.field);
      if (fd.cpp_type() == pb::FieldDescriptor::CPPTYPE_DOUBLE)
        r.SetDouble(&m, &fd, c.value);
      else
        r.SetBool(&m, &fd, c.kind != PlaybackCommand::Kind::Loop || c.value != 0.0);
    }
  }
  void needsOne(const char*) {}
};

struct Decoder {
  explicit Decoder(const pb::Message& message) : m(message), r(*message.GetReflection()) {}
  const pb::Message& m;
  const pb::Reflection& r;
  std::string error;

  void node(int& v, const Field& f) {
    const pb::FieldDescriptor& fd = fieldOf(m, f);
    v = fd.has_presence() && f.lo == -1 && !r.HasField(m, &fd) ? -1 : r.GetInt32(m, &fd);
  }
  void layer(int& v, const Field& f) { v = r.GetInt32(m, &fieldOf(m, f)); }
  void client(std::string& v, const Field& f) { v = r.GetString(m, &fieldOf(m, f)); }
  template <size_t N>
  void choice(FreezeMode& v, const Field& f, const char* const (&names)[N]) {
    const std::string name = r.GetEnum(m, &fieldOf(m, f))->name();
    for (size_t k = 0; k < N; ++k)
      if (sameChoice(name, names[k])) {
        v = static_cast<FreezeMode>(k);
        return;
      }
    if (error.empty()) error = std::string(f.label) + " must be " + alternatives({std::begin(names), std::end(names)});
  }
  void number(std::optional<double>& v, const Field& f) {
    const pb::FieldDescriptor& fd = fieldOf(m, f);
    if (r.HasField(m, &fd)) v = r.GetDouble(m, &fd);
  }
  void vector(std::optional<Vec3>& v, const Field& f) {
    const pb::FieldDescriptor& fd = fieldOf(m, f);
    if (r.HasField(m, &fd)) v = fromProto(static_cast<const v1::Vec3&>(r.GetMessage(m, &fd)));
  }
  void flag(bool& v, const Field& f) { v = r.GetBool(m, &fieldOf(m, f)); }
  template <size_t N>
  void oneOf(PlaybackCommand& c, const fields::Action (&actions)[N]) {
    std::string list;
    for (const fields::Action& a : actions) {
      list += std::string(list.empty() ? "" : ", ") + a.field.name;
      const pb::FieldDescriptor& fd = fieldOf(m, a.field);
      if (!r.HasField(m, &fd)) continue;
      c.kind = a.kind;
      c.value = fd.cpp_type() == pb::FieldDescriptor::CPPTYPE_DOUBLE ? r.GetDouble(m, &fd)
                : a.kind == PlaybackCommand::Kind::Loop              ? (r.GetBool(m, &fd) ? 1.0 : 0.0)
                                                                     : 0.0;
      return;
    }
    if (error.empty()) error = "playback needs one of " + list;
  }
  void needsOne(const char*) {}
};

template <class C>
DecodedCommand decodeAs(const pb::Message& request) {
  C command;
  Decoder d(request);
  describe(command, d);
  if (!d.error.empty()) return d.error;
  return Command(std::move(command));
}

}  // namespace

void encodeCommand(const Command& command, pb::Message* request) {
  Command copy = command;
  Encoder e(*request);
  std::visit([&](auto& c) { describe(c, e); }, copy);
}

DecodedCommand decodeCommand(const pb::Message& request) {
  const pb::Descriptor* d = request.GetDescriptor();
#define MHG_DECODE(C, Rpc) \
  if (d == v1::Rpc##Request::descriptor()) return decodeAs<C>(request);
  MHG_COMMAND_RPCS(MHG_DECODE)
#undef MHG_DECODE
  return std::string(d->name() + " is not a command");
}

}  // namespace mhg::wire
