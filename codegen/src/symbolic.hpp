// A symbolic scalar for the generator: every arithmetic operation on a Sym
// appends a node to the current ExpressionGraph, which hash-conses nodes
// (common subexpressions are shared by construction), folds constants,
// applies algebraic identities (x*0, x*1, x+0, -(-x), ...) and can
// differentiate. The templated algorithms in include/hitflux/algorithms/ run
// unchanged on it.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

namespace hitflux::codegen {

enum class Op : std::uint8_t { kConst, kInput, kSin, kCos, kNeg, kAdd, kSub, kMul };

struct Node {
  Op op = Op::kConst;
  std::int32_t a = -1;  ///< first operand (node id), or input index for kInput
  std::int32_t b = -1;  ///< second operand (node id)
  double value = 0.0;   ///< for kConst
  /// Hash of the expression's structure (operation, constant bits, input names,
  /// operands' shapes, commutative operands unordered). Unlike the node id, it
  /// does not depend on the order in which the expressions were built.
  std::uint64_t shape = 0;
  std::int32_t height = 0;  ///< 0 for leaves, else 1 + the operands' largest height
};

/// Inputs are named by a group (e.g. "q", "qd", "u") and an index within it.
struct InputName {
  std::string group;
  int index = 0;
  int column = -1;  ///< >= 0 for a matrix input, printed group(index, column)
};

class ExpressionGraph {
 public:
  ExpressionGraph();

  std::int32_t constant(double v);
  std::int32_t input(const std::string& group, int index, int column = -1);
  std::int32_t unary(Op op, std::int32_t a);
  std::int32_t binary(Op op, std::int32_t a, std::int32_t b);

  const Node& node(std::int32_t id) const { return nodes_[static_cast<std::size_t>(id)]; }
  std::size_t size() const { return nodes_.size(); }
  const InputName& input_name(std::int32_t id) const;
  bool is_constant(std::int32_t id, double v) const;

  /// d(node)/d(input node `variable`), as a node of this graph (forward mode,
  /// memoised per variable).
  std::int32_t derivative(std::int32_t id, std::int32_t variable);
  /// Gradient of the scalar `output` with respect to each of `variables`
  /// (reverse mode over the subgraph of `output`, users before operands in
  /// (height, shape) order, so the sums of adjoints are associated the same
  /// way whatever order the graph was built in).
  std::vector<std::int32_t> gradient(std::int32_t output,
                                     const std::vector<std::int32_t>& variables);

 private:
  std::int32_t intern(Node n);
  struct Key {
    Op op;
    std::int32_t a, b;
    std::uint64_t bits;
    bool operator==(const Key& o) const {
      return op == o.op && a == o.a && b == o.b && bits == o.bits;
    }
  };
  struct KeyHash {
    std::size_t operator()(const Key& k) const;
  };
  std::vector<Node> nodes_;
  std::vector<InputName> input_names_;
  std::unordered_map<Key, std::int32_t, KeyHash> table_;
  std::unordered_map<std::int32_t, std::unordered_map<std::int32_t, std::int32_t>> derivative_memo_;
  std::int32_t zero_;
  std::int32_t one_;
};

/// The graph that Sym operations write to (the generator is single-threaded;
/// set it with GraphScope).
ExpressionGraph& current_graph();

class GraphScope {
 public:
  explicit GraphScope(ExpressionGraph& g);
  ~GraphScope();
  GraphScope(const GraphScope&) = delete;
  GraphScope& operator=(const GraphScope&) = delete;

 private:
  ExpressionGraph* previous_;
};

class Sym {
 public:
  Sym() : id_(current_graph().constant(0.0)) {}
  Sym(double v) : id_(current_graph().constant(v)) {}  // NOLINT(google-explicit-constructor)
  Sym(int v) : id_(current_graph().constant(static_cast<double>(v))) {}  // NOLINT
  static Sym from_id(std::int32_t id) {
    Sym s;
    s.id_ = id;
    return s;
  }
  static Sym input(const std::string& group, int index, int column = -1) {
    return from_id(current_graph().input(group, index, column));
  }
  std::int32_t id() const { return id_; }

  Sym& operator+=(const Sym& o) { return *this = *this + o; }
  Sym& operator-=(const Sym& o) { return *this = *this - o; }
  Sym& operator*=(const Sym& o) { return *this = *this * o; }

  friend Sym operator+(const Sym& x, const Sym& y) {
    return from_id(current_graph().binary(Op::kAdd, x.id_, y.id_));
  }
  friend Sym operator-(const Sym& x, const Sym& y) {
    return from_id(current_graph().binary(Op::kSub, x.id_, y.id_));
  }
  friend Sym operator*(const Sym& x, const Sym& y) {
    return from_id(current_graph().binary(Op::kMul, x.id_, y.id_));
  }
  friend Sym operator-(const Sym& x) { return from_id(current_graph().unary(Op::kNeg, x.id_)); }
  friend Sym sin(const Sym& x) { return from_id(current_graph().unary(Op::kSin, x.id_)); }
  friend Sym cos(const Sym& x) { return from_id(current_graph().unary(Op::kCos, x.id_)); }

 private:
  std::int32_t id_;
};

}  // namespace hitflux::codegen

namespace Eigen {
template <>
struct NumTraits<hitflux::codegen::Sym> : GenericNumTraits<hitflux::codegen::Sym> {
  using Real = hitflux::codegen::Sym;
  using NonInteger = hitflux::codegen::Sym;
  using Nested = hitflux::codegen::Sym;
  using Literal = hitflux::codegen::Sym;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 1,
    ReadCost = 1,
    AddCost = 1,
    MulCost = 1
  };
};
}  // namespace Eigen
