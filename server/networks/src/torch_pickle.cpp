#include "torch_pickle.h"

#include <cstring>
#include <map>
#include <memory>
#include <stdexcept>

namespace mhg::networks::detail {
namespace {

// A pickled value. Containers are shared: the memo refers to the object the stack holds, and
// SETITEMS fills a dict after it was memoised.
struct Value;
using Ref = std::shared_ptr<Value>;
struct Value {
  enum class Kind { None, Bool, Int, Float, String, Tuple, List, Dict, Global, Storage, Tensor, Mark };
  Kind kind = Kind::None;
  int64_t integer = 0;
  double real = 0;
  std::string text;  // a string; a global as "module name"
  std::vector<Ref> items;                      // a tuple's or list's
  std::vector<std::pair<Ref, Ref>> entries;    // a dict's
  PickledStorage storage;
  PickledTensor tensor;
  bool module = false;  // a dict that stands for a torch::serialize module: BUILD fills it
};

Ref make(Value::Kind k) {
  auto v = std::make_shared<Value>();
  v->kind = k;
  return v;
}

constexpr size_t kMaxStack = 1 << 16;
constexpr size_t kMaxMemo = 1 << 22;
constexpr size_t kMaxDims = 16;

const char* kindName(Value::Kind k) {
  static const char* names[] = {"None", "a bool", "an int",   "a float",  "a string", "a tuple",
                                "a list", "a dict", "a global", "a storage", "a tensor", "a mark"};
  return names[static_cast<int>(k)];
}

class Unpickler {
 public:
  explicit Unpickler(const std::string& b) : b_(b) {}

  Ref run() {
    while (true) {
      if (pos_ >= b_.size()) fail("ends before its STOP opcode");
      const size_t at = pos_;
      const unsigned char op = static_cast<unsigned char>(b_[pos_++]);
      switch (op) {
        case 0x80: byte(); break;                 // PROTO: 2, or later ones whose opcodes we know
        case 0x95: bytes(8); break;               // FRAME (protocol 4): a length we need not use
        case '.': return pop(at);                 // STOP
        case '(': push(make(Value::Kind::Mark)); break;
        case 'N': push(make(Value::Kind::None)); break;
        case 0x88: case 0x89: {                   // NEWTRUE, NEWFALSE
          Ref v = make(Value::Kind::Bool);
          v->integer = op == 0x88;
          push(v);
          break;
        }
        case 'K': integer(byte()); break;         // BININT1
        case 'M': integer(little(2)); break;      // BININT2
        case 'J': integer(static_cast<int32_t>(little(4))); break;  // BININT
        case 0x8a: {                              // LONG1: little-endian two's complement
          const size_t n = byte();
          if (n > 8) fail("holds an integer wider than 64 bits", at);
          const std::string d = bytes(n);
          uint64_t u = 0;
          for (size_t i = 0; i < n; ++i) u |= static_cast<uint64_t>(static_cast<unsigned char>(d[i])) << (8 * i);
          if (n > 0 && n < 8 && (static_cast<unsigned char>(d[n - 1]) & 0x80)) u |= ~uint64_t{0} << (8 * n);
          integer(static_cast<int64_t>(u));
          break;
        }
        case 'G': {                               // BINFLOAT: big-endian double
          const std::string d = bytes(8);
          uint64_t u = 0;
          for (int i = 0; i < 8; ++i) u = (u << 8) | static_cast<unsigned char>(d[i]);
          Ref v = make(Value::Kind::Float);
          std::memcpy(&v->real, &u, 8);
          push(v);
          break;
        }
        case 'X': string(bytes(little(4))); break;  // BINUNICODE
        case 0x8c: string(bytes(byte())); break;    // SHORT_BINUNICODE
        case 'T': string(bytes(little(4))); break;  // BINSTRING
        case 'U': string(bytes(byte())); break;     // SHORT_BINSTRING
        case 'c': {                                 // GLOBAL "module\nname\n"
          const std::string module = line(), name = line();
          Ref v = make(Value::Kind::Global);
          v->text = module + " " + name;
          push(v);
          break;
        }
        case ')': push(make(Value::Kind::Tuple)); break;
        case ']': push(make(Value::Kind::List)); break;
        case '}': push(make(Value::Kind::Dict)); break;
        case 't': {                                 // TUPLE
          Ref v = make(Value::Kind::Tuple);
          v->items = popToMark(at);
          push(v);
          break;
        }
        case 0x85: case 0x86: case 0x87: {          // TUPLE1..3
          Ref v = make(Value::Kind::Tuple);
          v->items.resize(op - 0x84);
          for (size_t i = v->items.size(); i-- > 0;) v->items[i] = pop(at);
          push(v);
          break;
        }
        case 'q': memo(byte(), at); break;          // BINPUT
        case 'r': memo(little(4), at); break;       // LONG_BINPUT
        case 'h': recall(byte(), at); break;        // BINGET
        case 'j': recall(little(4), at); break;     // LONG_BINGET
        case 'a': {                                 // APPEND
          Ref x = pop(at);
          expect(top(at), Value::Kind::List, "APPEND", at)->items.push_back(x);
          break;
        }
        case 'e': {                                 // APPENDS
          std::vector<Ref> xs = popToMark(at);
          Ref list = expect(top(at), Value::Kind::List, "APPENDS", at);
          list->items.insert(list->items.end(), xs.begin(), xs.end());
          break;
        }
        case 's': {                                 // SETITEM
          Ref value = pop(at), key = pop(at);
          expect(top(at), Value::Kind::Dict, "SETITEM", at)->entries.emplace_back(key, value);
          break;
        }
        case 'u': {                                 // SETITEMS
          std::vector<Ref> xs = popToMark(at);
          if (xs.size() % 2) fail("SETITEMS has a key without a value", at);
          Ref dict = expect(top(at), Value::Kind::Dict, "SETITEMS", at);
          for (size_t i = 0; i < xs.size(); i += 2) dict->entries.emplace_back(xs[i], xs[i + 1]);
          break;
        }
        case 0x81: {                                // NEWOBJ: the root module of a torch::serialize archive
          Ref args = expect(pop(at), Value::Kind::Tuple, "NEWOBJ's arguments", at);
          Ref type = expect(pop(at), Value::Kind::Global, "NEWOBJ's class", at);
          if (type->text != "__torch__ Module" || !args->items.empty())
            fail("creates a " + type->text + ", which a state_dict does not", at);
          Ref v = make(Value::Kind::Dict);
          v->module = true;
          push(v);
          break;
        }
        case 'b': {                                 // BUILD: an OrderedDict's attributes (_metadata, ignored),
          Ref state = pop(at);                      // or a module's parameters (its state_dict)
          Ref target = expect(top(at), Value::Kind::Dict, "BUILD", at);
          if (target->module) {
            if (!target->entries.empty()) fail("builds a module twice", at);
            target->entries = expect(state, Value::Kind::Dict, "a module's state", at)->entries;
          }
          break;
        }
        case 'R': {                                 // REDUCE
          Ref args = expect(pop(at), Value::Kind::Tuple, "REDUCE's arguments", at);
          Ref callable = expect(pop(at), Value::Kind::Global, "REDUCE's callable", at);
          push(reduce(callable->text, args->items, at));
          break;
        }
        case 'Q': push(persistent(pop(at), at)); break;  // BINPERSID
        default: {
          char what[64];
          std::snprintf(what, sizeof what, "uses opcode 0x%02x, which a state_dict does not", op);
          fail(what, at);
        }
      }
    }
  }

 private:
  [[noreturn]] void fail(const std::string& what, size_t at = std::string::npos) const {
    throw std::runtime_error("the pickle " + what + " (byte " + std::to_string(at == std::string::npos ? pos_ : at) + ")");
  }
  unsigned byte() {
    if (pos_ >= b_.size()) fail("is cut short");
    return static_cast<unsigned char>(b_[pos_++]);
  }
  uint64_t little(int n) {
    uint64_t v = 0;
    for (int i = 0; i < n; ++i) v |= static_cast<uint64_t>(byte()) << (8 * i);
    return v;
  }
  std::string bytes(uint64_t n) {
    if (n > b_.size() - pos_) fail("is cut short");
    std::string s = b_.substr(pos_, n);
    pos_ += n;
    return s;
  }
  std::string line() {
    const size_t end = b_.find('\n', pos_);
    if (end == std::string::npos || end - pos_ > 256) fail("has a GLOBAL without its name");
    std::string s = b_.substr(pos_, end - pos_);
    pos_ = end + 1;
    return s;
  }
  void push(Ref v) {
    if (stack_.size() >= kMaxStack) fail("nests deeper than a state_dict does");
    stack_.push_back(std::move(v));
  }
  Ref pop(size_t at) {
    if (stack_.empty() || stack_.back()->kind == Value::Kind::Mark) fail("pops an empty stack", at);
    Ref v = stack_.back();
    stack_.pop_back();
    return v;
  }
  Ref top(size_t at) {
    if (stack_.empty()) fail("pops an empty stack", at);
    return stack_.back();
  }
  std::vector<Ref> popToMark(size_t at) {
    size_t m = stack_.size();
    while (m > 0 && stack_[m - 1]->kind != Value::Kind::Mark) --m;
    if (m == 0) fail("has no MARK to pop to", at);
    std::vector<Ref> xs(stack_.begin() + static_cast<std::ptrdiff_t>(m), stack_.end());
    stack_.resize(m - 1);
    return xs;
  }
  Ref expect(Ref v, Value::Kind k, const char* what, size_t at) const {
    if (v->kind != k) fail(std::string(what) + " is " + kindName(v->kind) + ", not " + kindName(k), at);
    return v;
  }
  void integer(int64_t i) {
    Ref v = make(Value::Kind::Int);
    v->integer = i;
    push(v);
  }
  void string(std::string s) {
    Ref v = make(Value::Kind::String);
    v->text = std::move(s);
    push(v);
  }
  void memo(uint64_t i, size_t at) {
    if (i >= kMaxMemo) fail("memoises at an index past any state_dict's", at);
    memo_[i] = top(at);
  }
  void recall(uint64_t i, size_t at) {
    const auto it = memo_.find(i);
    if (it == memo_.end()) fail("recalls memo " + std::to_string(i) + ", which was never stored", at);
    push(it->second);
  }
  int64_t intAt(const std::vector<Ref>& xs, size_t i, const char* what, size_t at) const {
    if (i >= xs.size() || xs[i]->kind != Value::Kind::Int) fail(std::string(what) + " is not an integer", at);
    return xs[i]->integer;
  }
  std::vector<int64_t> dims(const Ref& t, const char* what, size_t at) const {
    if (t->kind != Value::Kind::Tuple || t->items.size() > kMaxDims) fail(std::string(what) + " is not a tuple of integers", at);
    std::vector<int64_t> d;
    for (size_t i = 0; i < t->items.size(); ++i) d.push_back(intAt(t->items, i, what, at));
    return d;
  }

  // ('storage', torch.<Type>Storage, key, location, elements): the location is ignored.
  Ref persistent(const Ref& id, size_t at) {
    const auto& xs = id->items;
    if (id->kind != Value::Kind::Tuple || xs.size() != 5 || xs[0]->kind != Value::Kind::String ||
        xs[0]->text != "storage" || xs[1]->kind != Value::Kind::Global || xs[2]->kind != Value::Kind::String ||
        xs[3]->kind != Value::Kind::String)
      fail("has a persistent id that is not a storage", at);
    const std::string& type = xs[1]->text;
    if (type.rfind("torch ", 0) != 0) fail("has a storage of type '" + type + "'", at);
    Ref v = make(Value::Kind::Storage);
    v->storage.type = type.substr(6);
    v->storage.key = xs[2]->text;
    v->storage.elements = intAt(xs, 4, "a storage's size", at);
    if (v->storage.elements < 0) fail("has a storage of negative size", at);
    return v;
  }

  Ref reduce(const std::string& callable, const std::vector<Ref>& args, size_t at) {
    if (callable == "collections OrderedDict") {
      if (!args.empty()) fail("builds an OrderedDict from arguments", at);
      return make(Value::Kind::Dict);
    }
    if (callable == "torch._utils _rebuild_tensor_v2" || callable == "torch._utils _rebuild_tensor") {
      // (storage, offset, sizes, strides[, requires_grad, backward_hooks[, metadata]])
      if (args.size() < 4 || args.size() > 7 || args[0]->kind != Value::Kind::Storage)
        fail("rebuilds a tensor from other arguments than a storage, offset, sizes and strides", at);
      Ref v = make(Value::Kind::Tensor);
      v->tensor.storage = args[0]->storage;
      v->tensor.offset = intAt(args, 1, "a tensor's offset", at);
      v->tensor.sizes = dims(args[2], "a tensor's sizes", at);
      v->tensor.strides = dims(args[3], "a tensor's strides", at);
      if (v->tensor.sizes.size() != v->tensor.strides.size()) fail("has a tensor whose sizes and strides differ in length", at);
      return v;
    }
    if (callable == "torch.jit._pickle restore_type_tag") {  // (dict, "Dict[str, Tensor]"): LibTorch's pickle_save
      if (args.size() != 2 || args[0]->kind != Value::Kind::Dict || args[1]->kind != Value::Kind::String)
        fail("tags something other than a dict with a type", at);
      return args[0];
    }
    if (callable == "torch._utils _rebuild_parameter") {  // (tensor, requires_grad, backward_hooks)
      if (args.empty() || args[0]->kind != Value::Kind::Tensor) fail("rebuilds a parameter from no tensor", at);
      return args[0];
    }
    fail("calls " + callable + ", which a state_dict does not", at);
  }

  const std::string& b_;
  size_t pos_ = 0;
  std::vector<Ref> stack_;
  std::map<uint64_t, Ref> memo_;
};

}  // namespace

std::vector<std::pair<std::string, PickledTensor>> unpickleStateDict(const std::string& bytes) {
  const Ref root = Unpickler(bytes).run();
  if (root->kind != Value::Kind::Dict)
    throw std::runtime_error(std::string("the pickle holds ") + kindName(root->kind) + ", not a state_dict");
  std::vector<std::pair<std::string, PickledTensor>> out;
  for (const auto& [k, v] : root->entries) {
    if (k->kind != Value::Kind::String) throw std::runtime_error("the state_dict has a key that is not a string");
    if (v->kind != Value::Kind::Tensor)
      throw std::runtime_error("the state_dict's '" + k->text + "' is " + kindName(v->kind) + ", not a tensor");
    out.emplace_back(k->text, v->tensor);
  }
  return out;
}

}  // namespace mhg::networks::detail
