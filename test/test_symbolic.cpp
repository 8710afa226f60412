// The generator's symbolic scalar: folding, sharing, and derivatives checked
// against hand-derived results.
#include <doctest/doctest.h>

#include <cmath>

#include "symbolic.hpp"

using hitflux::codegen::ExpressionGraph;
using hitflux::codegen::GraphScope;
using hitflux::codegen::Op;
using hitflux::codegen::Sym;

namespace {

/// Evaluates node `id` with the given inputs (group "x", index i -> x[i]).
double evaluate(const ExpressionGraph& g, std::int32_t id, const std::vector<double>& x) {
  const auto& n = g.node(id);
  switch (n.op) {
    case Op::kConst:
      return n.value;
    case Op::kInput:
      return x[static_cast<std::size_t>(g.input_name(id).index)];
    case Op::kSin:
      return std::sin(evaluate(g, n.a, x));
    case Op::kCos:
      return std::cos(evaluate(g, n.a, x));
    case Op::kNeg:
      return -evaluate(g, n.a, x);
    case Op::kAdd:
      return evaluate(g, n.a, x) + evaluate(g, n.b, x);
    case Op::kSub:
      return evaluate(g, n.a, x) - evaluate(g, n.b, x);
    case Op::kMul:
      return evaluate(g, n.a, x) * evaluate(g, n.b, x);
  }
  return NAN;
}

}  // namespace

TEST_CASE("constants fold and identities vanish") {
  ExpressionGraph g;
  GraphScope scope(g);
  const Sym x = Sym::input("x", 0);
  CHECK(g.is_constant((Sym(2.0) * Sym(3.0) + Sym(1.0)).id(), 7.0));
  CHECK((x * Sym(1.0)).id() == x.id());
  CHECK((x + Sym(0.0)).id() == x.id());
  CHECK(g.is_constant((x * Sym(0.0)).id(), 0.0));
  CHECK((-(-x)).id() == x.id());
  CHECK(g.is_constant((x - x).id(), 0.0));
  CHECK((Sym(2.0) + (Sym(3.0) + x)).id() == (Sym(5.0) + x).id());
}

TEST_CASE("common subexpressions are one node, sin and cos of a joint computed once") {
  ExpressionGraph g;
  GraphScope scope(g);
  const Sym x = Sym::input("x", 0);
  const Sym y = Sym::input("x", 1);
  CHECK((x * y).id() == (y * x).id());
  CHECK((x + y).id() == (y + x).id());
  const std::size_t before = g.size();
  const Sym a = sin(x) * cos(x);
  const Sym b = cos(x) * sin(x);
  CHECK(a.id() == b.id());
  CHECK(g.size() == before + 3);
}

TEST_CASE("forward and reverse derivatives agree with the hand-derived ones") {
  ExpressionGraph g;
  GraphScope scope(g);
  const Sym x = Sym::input("x", 0);
  const Sym y = Sym::input("x", 1);
  // f = sin(x) * y^2 - cos(x * y) + 3 x
  const Sym f = sin(x) * y * y - cos(x * y) + Sym(3.0) * x;
  const std::vector<double> at{0.7, -1.3};
  const double fx = std::cos(0.7) * 1.69 + std::sin(0.7 * -1.3) * -1.3 + 3.0;
  const double fy = std::sin(0.7) * 2 * -1.3 + std::sin(0.7 * -1.3) * 0.7;
  CHECK(evaluate(g, g.derivative(f.id(), x.id()), at) == doctest::Approx(fx).epsilon(1e-14));
  CHECK(evaluate(g, g.derivative(f.id(), y.id()), at) == doctest::Approx(fy).epsilon(1e-14));
  const auto grad = g.gradient(f.id(), {x.id(), y.id()});
  CHECK(evaluate(g, grad[0], at) == doctest::Approx(fx).epsilon(1e-14));
  CHECK(evaluate(g, grad[1], at) == doctest::Approx(fy).epsilon(1e-14));
  // d/dx of something independent of x is the zero constant.
  CHECK(g.is_constant(g.derivative((y * y).id(), x.id()), 0.0));
}
