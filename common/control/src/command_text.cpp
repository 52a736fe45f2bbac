#include "mhg/control/command_text.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <sstream>

namespace mhg {
namespace {

using Words = std::vector<std::string>;

// Numbers as typed: "nan" and "inf" parse, and validation refuses them with the same message
// the server gives.
double number(const std::string& text, const std::string& what) {
  char* end = nullptr;
  const double v = text.empty() ? 0.0 : std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0') throw std::invalid_argument(what + ": '" + text + "' is not a number");
  return v;
}

int integer(const std::string& text, const std::string& what) {
  const double v = number(text, what);
  if (v != std::floor(v) || std::abs(v) > 1e9) throw std::invalid_argument(what + ": '" + text + "' is not an integer");
  return static_cast<int>(v);
}

Vec3 vec3(const std::string& text, const std::string& what) {
  Words parts;
  std::stringstream ss(text);
  for (std::string p; std::getline(ss, p, ',');) parts.push_back(p);
  if (parts.size() != 3 || text.back() == ',') throw std::invalid_argument(what + ": '" + text + "' is not x,y,z");
  return {number(parts[0], what), number(parts[1], what), number(parts[2], what)};
}

std::string exact(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string flagName(const Field& f) { return std::string("--") + f.name; }

// The words a verb takes, from its command's fields.
struct WordLister {
  const Verb& verb;
  std::vector<VerbWord> words;

  void add(const Field& f, bool takesValue, std::vector<std::string> choices = {}) {
    VerbWord w;
    w.name = f.positional ? f.name : flagName(f);
    w.metavar = takesValue ? f.metavar : "";
    w.help = f.help;
    w.positional = f.positional;
    w.required = f.required;
    w.noun = f.noun;
    w.choices = std::move(choices);
    words.push_back(std::move(w));
  }
  void node(int&, const Field& f) { add(f, true); }
  void layer(int&, const Field& f) { add(f, true); }
  void client(std::string&, const Field&) {}  // the session's name, never written
  template <size_t N>
  void choice(FreezeMode&, const Field& f, const char* const (&)[N]) {
    if (!verb.choices.empty()) add(f, true, verb.choices);
  }
  void number(std::optional<double>&, const Field& f) { add(f, true); }
  void vector(std::optional<Vec3>&, const Field& f) { add(f, true); }
  void flag(bool&, const Field& f) { add(f, false); }
  template <size_t N>
  void oneOf(PlaybackCommand& c, const fields::Action (&actions)[N]) {
    for (const fields::Action& a : actions)
      if (a.kind == c.kind && a.number) add(a.field, true);
  }
  void needsOne(const char*) {}
};

// Reads the words into the verb's preset command.
struct Parser {
  const Verb& verb;
  const std::string& clientName;
  std::map<std::string, std::string> flags;  // --name -> value ("" for a bare flag)
  Words positional;
  size_t nextPositional = 0;

  // The word for a field, or null when it was not written.
  const std::string* word(const Field& f) {
    if (f.positional) return nextPositional < positional.size() ? &positional[nextPositional++] : nullptr;
    auto it = flags.find(flagName(f));
    return it == flags.end() ? nullptr : &it->second;
  }
  static std::string what(const Field& f) { return f.positional ? f.name : flagName(f); }

  void node(int& v, const Field& f) {
    if (const std::string* w = word(f)) v = integer(*w, what(f));
  }
  void layer(int& v, const Field& f) { node(v, f); }
  void client(std::string& v, const Field&) { v = clientName; }
  template <size_t N>
  void choice(FreezeMode& v, const Field& f, const char* const (&names)[N]) {
    if (verb.choices.empty()) return;
    const std::string* w = word(f);
    if (!w) return;
    for (const std::string& c : verb.choices)
      if (*w == c)
        for (size_t k = 0; k < N; ++k)
          if (*w == names[k]) {
            v = static_cast<FreezeMode>(k);
            return;
          }
    throw std::invalid_argument(std::string(verb.name) + ": " + flagName(f) + " must be " +
                                alternatives(verb.choices) + ", not '" + *w + "'");
  }
  void number(std::optional<double>& v, const Field& f) {
    if (const std::string* w = word(f)) v = mhg::number(*w, what(f));
  }
  void vector(std::optional<Vec3>& v, const Field& f) {
    if (const std::string* w = word(f)) v = vec3(*w, what(f));
  }
  void flag(bool& v, const Field& f) { v = word(f) != nullptr; }
  template <size_t N>
  void oneOf(PlaybackCommand& c, const fields::Action (&actions)[N]) {
    for (const fields::Action& a : actions)
      if (a.kind == c.kind && a.number)
        if (const std::string* w = word(a.field)) c.value = mhg::number(*w, what(a.field));
  }
  void needsOne(const char*) {}
};

// Writes a command's words; fields at their preset values are left out where the grammar
// allows.
struct Printer {
  const Verb& verb;
  Words words;

  void put(const Field& f, const std::string& value) {
    if (!f.positional) words.push_back(flagName(f));
    words.push_back(value);
  }
  void node(int& v, const Field& f) {
    if (!(v == -1 && f.lo == -1)) put(f, std::to_string(v));
  }
  void layer(int& v, const Field& f) { put(f, std::to_string(v)); }
  void client(std::string&, const Field&) {}
  template <size_t N>
  void choice(FreezeMode& v, const Field& f, const char* const (&names)[N]) {
    if (!verb.choices.empty()) put(f, names[static_cast<size_t>(v)]);
  }
  void number(std::optional<double>& v, const Field& f) {
    if (v) put(f, exact(*v));
  }
  void vector(std::optional<Vec3>& v, const Field& f) {
    if (v) put(f, exact(v->x()) + "," + exact(v->y()) + "," + exact(v->z()));
  }
  void flag(bool& v, const Field& f) {
    if (v) words.push_back(flagName(f));
  }
  template <size_t N>
  void oneOf(PlaybackCommand& c, const fields::Action (&actions)[N]) {
    for (const fields::Action& a : actions)
      if (a.kind == c.kind && a.number) put(a.field, exact(c.value));
  }
  void needsOne(const char*) {}
};

}  // namespace

std::vector<VerbWord> verbWords(const Verb& verb) {
  Command c = verb.preset;
  WordLister lister{verb, {}};
  std::visit([&](auto& command) { describe(command, lister); }, c);
  return lister.words;
}

std::string usage(const Verb& verb) {
  std::string u = verb.name;
  for (const VerbWord& w : verbWords(verb)) {
    std::string word = w.positional ? w.metavar : w.metavar.empty() ? w.name : w.name + " " + w.metavar;
    u += " " + (w.required ? word : "[" + word + "]");
  }
  return u;
}

std::vector<std::string> splitWords(const std::string& line) {
  Words words;
  std::stringstream ss(line);
  for (std::string w; ss >> w;) words.push_back(w);
  return words;
}

Command parseCommand(const Words& words, const std::string& client) {
  if (words.empty()) throw std::invalid_argument("empty command");
  const Verb* verb = findVerb(words[0]);
  if (!verb) throw std::invalid_argument("unknown command '" + words[0] + "'");
  const std::string name = verb->name;
  const std::vector<VerbWord> expected = verbWords(*verb);

  Parser parser{*verb, client, {}, {}};
  for (size_t i = 1; i < words.size(); ++i) {
    const std::string& w = words[i];
    if (w.rfind("--", 0) != 0) {
      parser.positional.push_back(w);
      continue;
    }
    const VerbWord* flag = nullptr;
    for (const VerbWord& e : expected)
      if (!e.positional && e.name == w) flag = &e;
    if (!flag) throw std::invalid_argument(name + ": unknown option " + w);
    if (flag->metavar.empty()) {
      parser.flags[w] = "";
    } else {
      if (i + 1 >= words.size()) throw std::invalid_argument(name + ": " + w + " needs a value");
      parser.flags[w] = words[++i];
    }
  }
  // Positional words: how many, and what they are, for the message.
  size_t required = 0, allowed = 0;
  for (const VerbWord& e : expected)
    if (e.positional) {
      required += e.required;
      ++allowed;
    }
  if (parser.positional.size() < required || parser.positional.size() > allowed) {
    std::string what;
    for (const VerbWord& e : expected)
      if (e.positional) what += (what.empty() ? "" : ", ") + std::string(e.required ? "a " : "at most one ") + e.noun;
    if (what.empty()) {
      const std::string u = usage(*verb);
      what = u.size() > name.size() ? u.substr(name.size() + 1) : "no arguments";
    }
    throw std::invalid_argument(name + ": expected " + what);
  }
  for (const VerbWord& e : expected)
    if (!e.positional && e.required && !parser.flags.count(e.name))
      throw std::invalid_argument(name + ": " + e.name + " is required");

  Command command = verb->preset;
  std::visit([&](auto& c) { describe(c, parser); }, command);
  if (std::string e = validate(command); !e.empty()) throw std::invalid_argument(e);
  return command;
}

Words commandWords(const Command& command) {
  const Verb& verb = verbFor(command);
  Printer printer{verb, {verb.name}};
  Command copy = command;
  std::visit([&](auto& c) { describe(c, printer); }, copy);
  return printer.words;
}

std::string commandText(const Command& command) {
  std::string text;
  for (const std::string& w : commandWords(command)) text += (text.empty() ? "" : " ") + w;
  return text;
}

}  // namespace mhg
