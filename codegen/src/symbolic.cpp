#include "symbolic.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace hitflux::codegen {

namespace {

ExpressionGraph* g_current = nullptr;

std::uint64_t bits_of(double v) {
  if (v == 0.0) v = 0.0;  // fold -0.0 into +0.0
  std::uint64_t out = 0;
  std::memcpy(&out, &v, sizeof out);
  return out;
}

bool commutative(Op op) { return op == Op::kAdd || op == Op::kMul; }

bool has_second_operand(Op op) { return op == Op::kAdd || op == Op::kSub || op == Op::kMul; }

/// splitmix64's finaliser: a bijective 64-bit mix.
std::uint64_t mix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

std::uint64_t combine(std::uint64_t seed, std::uint64_t x) { return mix64(seed ^ mix64(x)); }

}  // namespace

ExpressionGraph& current_graph() {
  if (g_current == nullptr) throw std::logic_error("hitflux-codegen: no current expression graph");
  return *g_current;
}

GraphScope::GraphScope(ExpressionGraph& g) : previous_(g_current) { g_current = &g; }
GraphScope::~GraphScope() { g_current = previous_; }

std::size_t ExpressionGraph::KeyHash::operator()(const Key& k) const {
  std::uint64_t h = 1469598103934665603ull;
  auto mix = [&h](std::uint64_t x) { h ^= x + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2); };
  mix(static_cast<std::uint64_t>(k.op));
  mix(static_cast<std::uint64_t>(static_cast<std::uint32_t>(k.a)));
  mix(static_cast<std::uint64_t>(static_cast<std::uint32_t>(k.b)));
  mix(k.bits);
  return static_cast<std::size_t>(h);
}

ExpressionGraph::ExpressionGraph() {
  zero_ = constant(0.0);
  one_ = constant(1.0);
}

std::int32_t ExpressionGraph::intern(Node n) {
  const Key key{n.op, n.a, n.b, n.op == Op::kConst ? bits_of(n.value) : 0};
  const auto it = table_.find(key);
  if (it != table_.end()) return it->second;
  const auto id = static_cast<std::int32_t>(nodes_.size());
  if (n.op == Op::kConst && n.value == 0.0) n.value = 0.0;
  std::uint64_t shape = combine(0x6869746675782d73ull, static_cast<std::uint64_t>(n.op));
  switch (n.op) {
    case Op::kConst:
      shape = combine(shape, bits_of(n.value));
      break;
    case Op::kInput: {
      const InputName& name = input_names_[static_cast<std::size_t>(n.a)];
      for (const char c : name.group) shape = combine(shape, static_cast<unsigned char>(c));
      shape = combine(shape, static_cast<std::uint64_t>(name.index));
      shape = combine(shape, static_cast<std::uint64_t>(static_cast<std::int64_t>(name.column)));
      break;
    }
    default: {
      const Node& na = nodes_[static_cast<std::size_t>(n.a)];
      shape = combine(shape, na.shape);
      n.height = na.height + 1;
      if (has_second_operand(n.op)) {
        // Commutative operands arrive in shape order (binary()).
        const Node& nb = nodes_[static_cast<std::size_t>(n.b)];
        shape = combine(shape, nb.shape);
        n.height = std::max(n.height, nb.height + 1);
      }
      break;
    }
  }
  n.shape = shape;
  nodes_.push_back(n);
  table_.emplace(key, id);
  return id;
}

std::int32_t ExpressionGraph::constant(double v) {
  Node n;
  n.op = Op::kConst;
  n.value = v;
  return intern(n);
}

std::int32_t ExpressionGraph::input(const std::string& group, int index, int column) {
  std::size_t slot = input_names_.size();
  for (std::size_t i = 0; i < input_names_.size(); ++i) {
    const InputName& n = input_names_[i];
    if (n.group == group && n.index == index && n.column == column) slot = i;
  }
  if (slot == input_names_.size()) input_names_.push_back({group, index, column});
  Node n;
  n.op = Op::kInput;
  n.a = static_cast<std::int32_t>(slot);
  return intern(n);
}

const InputName& ExpressionGraph::input_name(std::int32_t id) const {
  const Node& n = node(id);
  if (n.op != Op::kInput) throw std::logic_error("hitflux-codegen: node is not an input");
  return input_names_[static_cast<std::size_t>(n.a)];
}

bool ExpressionGraph::is_constant(std::int32_t id, double v) const {
  const Node& n = node(id);
  return n.op == Op::kConst && n.value == v;
}

std::int32_t ExpressionGraph::unary(Op op, std::int32_t a) {
  const Node& na = node(a);
  if (na.op == Op::kConst) {
    switch (op) {
      case Op::kNeg:
        return constant(-na.value);
      case Op::kSin:
        return constant(std::sin(na.value));
      case Op::kCos:
        return constant(std::cos(na.value));
      default:
        break;
    }
  }
  if (op == Op::kNeg) {
    if (na.op == Op::kNeg) return na.a;
    if (na.op == Op::kSub) return binary(Op::kSub, na.b, na.a);
  }
  Node n;
  n.op = op;
  n.a = a;
  return intern(n);
}

std::int32_t ExpressionGraph::binary(Op op, std::int32_t a, std::int32_t b) {
  const Node na = node(a);
  const Node nb = node(b);
  const bool ca = na.op == Op::kConst;
  const bool cb = nb.op == Op::kConst;
  if (ca && cb) {
    switch (op) {
      case Op::kAdd:
        return constant(na.value + nb.value);
      case Op::kSub:
        return constant(na.value - nb.value);
      case Op::kMul:
        return constant(na.value * nb.value);
      default:
        break;
    }
  }
  switch (op) {
    case Op::kAdd:
      if (ca && na.value == 0.0) return b;
      if (cb && nb.value == 0.0) return a;
      if (nb.op == Op::kNeg) return binary(Op::kSub, a, nb.a);
      if (na.op == Op::kNeg) return binary(Op::kSub, b, na.a);
      // Gather constant terms: c1 + (c2 + x) -> (c1 + c2) + x.
      if (ca && nb.op == Op::kAdd && node(nb.a).op == Op::kConst) {
        return binary(Op::kAdd, constant(na.value + node(nb.a).value), nb.b);
      }
      if (cb && na.op == Op::kAdd && node(na.a).op == Op::kConst) {
        return binary(Op::kAdd, constant(nb.value + node(na.a).value), na.b);
      }
      if (ca && nb.op == Op::kSub && node(nb.a).op == Op::kConst) {
        return binary(Op::kSub, constant(na.value + node(nb.a).value), nb.b);
      }
      if (cb && na.op == Op::kSub && node(na.a).op == Op::kConst) {
        return binary(Op::kSub, constant(nb.value + node(na.a).value), na.b);
      }
      break;
    case Op::kSub:
      if (cb && nb.value == 0.0) return a;
      if (ca && na.value == 0.0) return unary(Op::kNeg, b);
      if (a == b) return zero_;
      if (nb.op == Op::kNeg) return binary(Op::kAdd, a, nb.a);
      if (na.op == Op::kNeg) return unary(Op::kNeg, binary(Op::kAdd, na.a, b));
      if (cb) return binary(Op::kAdd, constant(-nb.value), a);
      if (ca && nb.op == Op::kAdd && node(nb.a).op == Op::kConst) {
        return binary(Op::kSub, constant(na.value - node(nb.a).value), nb.b);
      }
      break;
    case Op::kMul:
      if ((ca && na.value == 0.0) || (cb && nb.value == 0.0)) return zero_;
      if (ca && na.value == 1.0) return b;
      if (cb && nb.value == 1.0) return a;
      if (ca && na.value == -1.0) return unary(Op::kNeg, b);
      if (cb && nb.value == -1.0) return unary(Op::kNeg, a);
      if (na.op == Op::kNeg) return unary(Op::kNeg, binary(Op::kMul, na.a, b));
      if (nb.op == Op::kNeg) return unary(Op::kNeg, binary(Op::kMul, a, nb.a));
      if (ca && nb.op == Op::kMul && node(nb.a).op == Op::kConst) {
        return binary(Op::kMul, constant(na.value * node(nb.a).value), nb.b);
      }
      if (cb && na.op == Op::kMul && node(na.a).op == Op::kConst) {
        return binary(Op::kMul, constant(nb.value * node(na.a).value), na.b);
      }
      if (ca && na.value < 0.0) return unary(Op::kNeg, binary(Op::kMul, constant(-na.value), b));
      if (cb && nb.value < 0.0) return unary(Op::kNeg, binary(Op::kMul, a, constant(-nb.value)));
      break;
    default:
      break;
  }
  Node n;
  n.op = op;
  n.a = a;
  n.b = b;
  if (commutative(op) && n.a != n.b) {
    // Constants first, then in shape order, so x*y and y*x are one node whose
    // operand order does not depend on which of x and y was built first.
    if (ca == cb && na.shape == nb.shape) {
      throw std::logic_error("hitflux-codegen: two expressions with the same shape hash");
    }
    const bool swap = (cb && !ca) || (ca == cb && nb.shape < na.shape);
    if (swap) std::swap(n.a, n.b);
  }
  return intern(n);
}

std::int32_t ExpressionGraph::derivative(std::int32_t id, std::int32_t variable) {
  auto& memo = derivative_memo_[variable];
  // Iterative post-order so deep graphs cannot overflow the stack.
  std::vector<std::pair<std::int32_t, bool>> stack{{id, false}};
  while (!stack.empty()) {
    auto [cur, expanded] = stack.back();
    if (memo.count(cur) != 0) {
      stack.pop_back();
      continue;
    }
    const Node n = node(cur);
    if (!expanded) {
      stack.back().second = true;
      if (n.op == Op::kNeg || n.op == Op::kSin || n.op == Op::kCos) stack.push_back({n.a, false});
      if (n.op == Op::kAdd || n.op == Op::kSub || n.op == Op::kMul) {
        stack.push_back({n.a, false});
        stack.push_back({n.b, false});
      }
      continue;
    }
    stack.pop_back();
    std::int32_t d = zero_;
    switch (n.op) {
      case Op::kConst:  // d stays zero_
        break;
      case Op::kInput:
        d = cur == variable ? one_ : zero_;
        break;
      case Op::kSin:
        d = binary(Op::kMul, memo.at(n.a), unary(Op::kCos, n.a));
        break;
      case Op::kCos:
        d = unary(Op::kNeg, binary(Op::kMul, memo.at(n.a), unary(Op::kSin, n.a)));
        break;
      case Op::kNeg:
        d = unary(Op::kNeg, memo.at(n.a));
        break;
      case Op::kAdd:
        d = binary(Op::kAdd, memo.at(n.a), memo.at(n.b));
        break;
      case Op::kSub:
        d = binary(Op::kSub, memo.at(n.a), memo.at(n.b));
        break;
      case Op::kMul:
        d = binary(Op::kAdd, binary(Op::kMul, memo.at(n.a), n.b),
                   binary(Op::kMul, n.a, memo.at(n.b)));
        break;
    }
    memo.emplace(cur, d);
  }
  return memo.at(id);
}

std::vector<std::int32_t> ExpressionGraph::gradient(std::int32_t output,
                                                    const std::vector<std::int32_t>& variables) {
  // Nodes reachable from output, users before their operands: by decreasing
  // height (a user is higher than its operands), then by shape, an order that
  // depends on the expressions only.
  std::vector<std::int32_t> order;
  {
    std::vector<char> seen(nodes_.size(), 0);
    std::vector<std::int32_t> stack{output};
    while (!stack.empty()) {
      const std::int32_t cur = stack.back();
      stack.pop_back();
      if (seen[static_cast<std::size_t>(cur)] != 0) continue;
      seen[static_cast<std::size_t>(cur)] = 1;
      order.push_back(cur);
      const Node& n = node(cur);
      if (n.op == Op::kNeg || n.op == Op::kSin || n.op == Op::kCos) stack.push_back(n.a);
      if (n.op == Op::kAdd || n.op == Op::kSub || n.op == Op::kMul) {
        stack.push_back(n.a);
        stack.push_back(n.b);
      }
    }
    std::sort(order.begin(), order.end(), [this](std::int32_t x, std::int32_t y) {
      const Node& nx = node(x);
      const Node& ny = node(y);
      if (nx.height != ny.height) return nx.height > ny.height;
      return nx.shape < ny.shape;
    });
    for (std::size_t i = 1; i < order.size(); ++i) {
      if (node(order[i - 1]).shape == node(order[i]).shape) {
        throw std::logic_error("hitflux-codegen: two expressions with the same shape hash");
      }
    }
  }
  std::unordered_map<std::int32_t, std::int32_t> adjoint;
  adjoint[output] = one_;
  auto accumulate = [&](std::int32_t target, std::int32_t contribution) {
    const auto it = adjoint.find(target);
    if (it == adjoint.end()) {
      adjoint.emplace(target, contribution);
    } else {
      it->second = binary(Op::kAdd, it->second, contribution);
    }
  };
  for (const std::int32_t cur : order) {
    const auto it = adjoint.find(cur);
    if (it == adjoint.end()) continue;
    const std::int32_t adj = it->second;
    if (is_constant(adj, 0.0)) continue;
    const Node n = node(cur);
    switch (n.op) {
      case Op::kConst:
      case Op::kInput:
        break;
      case Op::kSin:
        accumulate(n.a, binary(Op::kMul, adj, unary(Op::kCos, n.a)));
        break;
      case Op::kCos:
        accumulate(n.a, unary(Op::kNeg, binary(Op::kMul, adj, unary(Op::kSin, n.a))));
        break;
      case Op::kNeg:
        accumulate(n.a, unary(Op::kNeg, adj));
        break;
      case Op::kAdd:
        accumulate(n.a, adj);
        accumulate(n.b, adj);
        break;
      case Op::kSub:
        accumulate(n.a, adj);
        accumulate(n.b, unary(Op::kNeg, adj));
        break;
      case Op::kMul:
        accumulate(n.a, binary(Op::kMul, adj, n.b));
        accumulate(n.b, binary(Op::kMul, adj, n.a));
        break;
    }
  }
  std::vector<std::int32_t> out;
  out.reserve(variables.size());
  for (const std::int32_t v : variables) {
    const auto it = adjoint.find(v);
    out.push_back(it == adjoint.end() ? zero_ : it->second);
  }
  return out;
}

}  // namespace hitflux::codegen
