#include "emit.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>
#include <tuple>
#include <utility>
#include <vector>

#include "chain_model_of.hpp"
#include "hitflux/algorithms/crba.hpp"
#include "hitflux/algorithms/joint_transforms.hpp"
#include "hitflux/algorithms/kinematics.hpp"
#include "hitflux/algorithms/kinetic_energy.hpp"
#include "hitflux/algorithms/mobility_derivatives.hpp"
#include "hitflux/algorithms/rnea.hpp"
#include "symbolic.hpp"
#include "version.hpp"

namespace hitflux::codegen {

namespace {

namespace alg = ::hitflux::algorithms;

/// Shortest text that reads back as exactly v, always with a decimal point or
/// exponent so it is a double literal.
std::string literal(double v) {
  if (std::isinf(v)) {
    return v > 0 ? "std::numeric_limits<double>::infinity()"
                 : "-std::numeric_limits<double>::infinity()";
  }
  if (std::isnan(v)) throw std::logic_error("hitflux-codegen: NaN constant in a model");
  char buf[64];
  for (int precision = 1; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof buf, "%.*g", precision, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  std::string s(buf);
  if (s.find_first_of(".e") == std::string::npos) s += ".0";
  return s;
}

std::string operand(const std::string& s) { return s[0] == '-' ? "(" + s + ")" : s; }

struct Output {
  std::string lhs;
  std::int32_t node;
};

bool is_leaf(const Node& n) { return n.op == Op::kConst || n.op == Op::kInput; }

/// Distinct non-leaf operands of node `id` (0, 1 or 2).
std::vector<std::int32_t> operation_operands(const ExpressionGraph& g, std::int32_t id) {
  const Node& n = g.node(id);
  std::vector<std::int32_t> out;
  if (is_leaf(n)) return out;
  if (!is_leaf(g.node(n.a))) out.push_back(n.a);
  const bool has_b = n.op == Op::kAdd || n.op == Op::kSub || n.op == Op::kMul;
  if (has_b && n.b != n.a && !is_leaf(g.node(n.b))) out.push_back(n.b);
  return out;
}

/// Order of the operations computing `outputs`: depth first from the outputs
/// in their order, each operation after its operands (in their order in the
/// node, which for x + y and x * y is the shape order of symbolic.cpp). It is a
/// function of the expressions alone, not of the order the generator happened
/// to build them in, which C++ leaves unspecified within an expression.
std::vector<std::int32_t> schedule(const ExpressionGraph& g, const std::vector<Output>& outputs) {
  enum State : char { kTodo, kOpen, kDone };
  std::vector<State> state(g.size(), kTodo);
  std::vector<std::int32_t> order;
  std::vector<std::int32_t> stack;
  for (const Output& o : outputs) {
    stack.push_back(o.node);
    while (!stack.empty()) {
      const std::int32_t cur = stack.back();
      const auto ucur = static_cast<std::size_t>(cur);
      if (state[ucur] == kDone || is_leaf(g.node(cur))) {
        stack.pop_back();
        continue;
      }
      if (state[ucur] == kOpen) {
        state[ucur] = kDone;
        order.push_back(cur);
        stack.pop_back();
        continue;
      }
      state[ucur] = kOpen;
      const std::vector<std::int32_t> operands = operation_operands(g, cur);
      for (auto it = operands.rbegin(); it != operands.rend(); ++it) stack.push_back(*it);
    }
  }
  return order;
}

std::string leaf_text(const ExpressionGraph& g, std::int32_t id) {
  const Node& n = g.node(id);
  if (n.op == Op::kConst) return literal(n.value);
  const InputName& name = g.input_name(id);
  return name.group + "(" + std::to_string(name.index) +
         (name.column >= 0 ? ", " + std::to_string(name.column) : std::string()) + ")";
}

bool has_second_operand(Op op) { return op == Op::kAdd || op == Op::kSub || op == Op::kMul; }

/// Right-hand side of one operation on operand texts a and b.
std::string operation_text(Op op, const std::string& a, const std::string& b) {
  switch (op) {
    case Op::kSin:
    case Op::kCos: {
      // A joint angle's sine or cosine comes from the function's one
      // hitflux::sin_cos of that joint vector (see with_sin_cos).
      const std::size_t open = a.find('(');
      if (open != std::string::npos && a.back() == ')' &&
          a.find_first_not_of("0123456789", open + 1) == a.size() - 1) {
        return "sin_cos_" + a.substr(0, open) + (op == Op::kSin ? ".sin[" : ".cos[") +
               a.substr(open + 1, a.size() - open - 2) + "]";
      }
      return (op == Op::kSin ? "std::sin(" : "std::cos(") + a + ")";
    }
    case Op::kNeg:
      return "-" + operand(a);
    case Op::kAdd:
      return a + " + " + operand(b);
    case Op::kSub:
      return a + " - " + operand(b);
    case Op::kMul:
      return operand(a) + " * " + operand(b);
    default:
      break;
  }
  throw std::logic_error("hitflux-codegen: not an operation");
}

/// Prints the statements computing `outputs` from the graph: one temporary per
/// operation, in the order of schedule().
std::string emit_statements(const ExpressionGraph& g, const std::vector<Output>& outputs,
                            std::size_t& operation_count) {
  std::vector<std::string> text(g.size());
  auto text_of = [&](std::int32_t id) -> std::string {
    if (is_leaf(g.node(id))) return leaf_text(g, id);
    return text[static_cast<std::size_t>(id)];
  };
  // All outputs are stored after every input has been read, so the compiler
  // need not assume an output store aliases an input it has yet to load.
  std::ostringstream out;
  int temporaries = 0;
  for (const std::int32_t cur : schedule(g, outputs)) {
    const Node& n = g.node(cur);
    const std::string rhs =
        operation_text(n.op, text_of(n.a), has_second_operand(n.op) ? text_of(n.b) : "");
    const std::string name = "v" + std::to_string(temporaries++);
    out << "  const double " << name << " = " << rhs << ";\n";
    text[static_cast<std::size_t>(cur)] = name;
  }
  operation_count = static_cast<std::size_t>(temporaries);
  for (const Output& o : outputs) out << "  " << o.lhs << " = " << text_of(o.node) << ";\n";
  return out.str();
}

/// Lanes of the LaneVector values of lane-emitted functions: the columns of a
/// joint-rate matrix (hitflux/generated_code.hpp pads the type to four).
constexpr int kLanes = 3;

struct LaneStatementCounts {
  std::size_t scalar = 0;  ///< operations on doubles
  std::size_t lanes = 0;   ///< operations on LaneVectors
};

/// Like emit_statements, for a graph that repeats one computation for every
/// column c of the matrix input `lane_group` (kLanes columns), as an
/// algorithm's loop over the columns does. kLanes operations that differ only
/// in the column form a group, printed once on LaneVectors (lane l computing
/// column l's copy): the same operation on lane l of the same groups, or on
/// lane l + s (mod kLanes) for a fixed shift s, and on lane-independent values
/// (one value for every lane, or one per lane). The rest is printed on doubles
/// and reads single lanes. Lane by lane, the arithmetic is that of the scalar
/// code, so the results are bitwise the same.
std::string emit_lane_statements(const ExpressionGraph& g, const std::vector<Output>& outputs,
                                 const std::string& lane_group, LaneStatementCounts& counts) {
  struct Operand {
    int group = -1;  // lane group, -1 lane-independent, -2 none (unary)
    int shift = 0;   // lane l reads lane (l + shift) mod kLanes of `group`
    auto key() const { return std::make_pair(group, shift); }
  };
  struct Group {
    Op op = Op::kInput;  // kInput: one row of the lane input
    int input_row = -1;
    std::array<Operand, 2> operand{};
    std::array<std::int32_t, kLanes> node{-1, -1, -1};
    std::array<std::array<std::int32_t, kLanes>, 2> independent{};  // lane-independent operands
    bool complete() const {
      return std::all_of(node.begin(), node.end(), [](std::int32_t n) { return n >= 0; });
    }
  };
  constexpr int kMixed = -2;  // depends on several lanes outside any group
  std::vector<int> group_of(g.size(), -1);
  std::vector<int> lane_of(g.size(), -1);
  std::vector<Group> groups;
  std::map<int, int> input_group;
  std::map<std::tuple<int, int, int, int, int>, std::vector<int>> candidates;
  auto classify_leaf = [&](std::int32_t id) {
    if (g.node(id).op != Op::kInput) return;
    const InputName& name = g.input_name(id);
    if (name.group != lane_group) return;
    if (name.column < 0 || name.column >= kLanes)
      throw std::logic_error("hitflux-codegen: lane input column out of range");
    const auto [it, fresh] = input_group.emplace(name.index, static_cast<int>(groups.size()));
    if (fresh) {
      Group grp;
      grp.input_row = name.index;
      groups.push_back(grp);
    }
    groups[static_cast<std::size_t>(it->second)].node[static_cast<std::size_t>(name.column)] = id;
    group_of[static_cast<std::size_t>(id)] = it->second;
    lane_of[static_cast<std::size_t>(id)] = name.column;
  };
  const std::vector<std::int32_t> order = schedule(g, outputs);
  // Groups are formed level by level (by height, then in schedule order): the
  // kLanes copies of one computation have the same height, so they meet while
  // their group is open, in column order as the depth-first schedule reaches
  // the columns' outputs one after the other.
  std::vector<std::int32_t> by_height = order;
  std::stable_sort(by_height.begin(), by_height.end(), [&g](std::int32_t x, std::int32_t y) {
    return g.node(x).height < g.node(y).height;
  });
  for (const std::int32_t cur : by_height) {
    const Node& n = g.node(cur);
    const auto ucur = static_cast<std::size_t>(cur);
    const int arity = has_second_operand(n.op) ? 2 : 1;
    const std::array<std::int32_t, 2> in{n.a, arity == 2 ? n.b : -1};
    // The operand in the latest group sets the lane (the others are rotated).
    int anchor = -1;
    bool mixed = false;
    for (int i = 0; i < arity; ++i) {
      const auto uo = static_cast<std::size_t>(in[static_cast<std::size_t>(i)]);
      if (is_leaf(g.node(in[static_cast<std::size_t>(i)])))
        classify_leaf(in[static_cast<std::size_t>(i)]);
      if (group_of[uo] == kMixed) mixed = true;
      if (group_of[uo] >= 0 &&
          (anchor < 0 ||
           group_of[uo] > group_of[static_cast<std::size_t>(in[static_cast<std::size_t>(anchor)])]))
        anchor = i;
    }
    if (!mixed && anchor < 0) continue;  // lane-independent
    std::array<Operand, 2> operand{Operand{}, Operand{-2, 0}};
    std::array<std::int32_t, 2> independent{-1, -1};
    int lane = -1;
    if (!mixed) {
      lane = lane_of[static_cast<std::size_t>(in[static_cast<std::size_t>(anchor)])];
      for (int i = 0; i < arity; ++i) {
        const auto ui = static_cast<std::size_t>(i);
        const auto uo = static_cast<std::size_t>(in[ui]);
        if (group_of[uo] >= 0) {
          operand[ui] = {group_of[uo], (lane_of[uo] - lane + kLanes) % kLanes};
        } else {
          operand[ui] = {-1, 0};
          independent[ui] = in[ui];
        }
      }
      // One group read at two shifts is left to scalars.
      if (arity == 2 && operand[0].group >= 0 && operand[0].group == operand[1].group &&
          operand[0].shift != operand[1].shift)
        mixed = true;
    }
    if (mixed) {
      group_of[ucur] = kMixed;
      continue;
    }
    if ((n.op == Op::kAdd || n.op == Op::kMul) && operand[1].key() < operand[0].key()) {
      std::swap(operand[0], operand[1]);
      std::swap(independent[0], independent[1]);
    }
    const auto key = std::make_tuple(static_cast<int>(n.op), operand[0].group, operand[0].shift,
                                     operand[1].group, operand[1].shift);
    std::vector<int>& list = candidates[key];
    const auto ul = static_cast<std::size_t>(lane);
    // The latest group with this lane free whose lane-independent operands
    // are the same, else the latest with this lane free (one value per lane).
    int chosen = -1;
    for (int pass = 0; pass < 2 && chosen < 0; ++pass) {
      for (auto it = list.rbegin(); it != list.rend() && chosen < 0; ++it) {
        const Group& grp = groups[static_cast<std::size_t>(*it)];
        if (grp.node[ul] >= 0) continue;
        bool same = true;
        for (std::size_t i = 0; i < 2; ++i) {
          if (operand[i].group != -1) continue;
          for (std::size_t l = 0; l < kLanes; ++l) {
            if (grp.node[l] >= 0 && grp.independent[i][l] != independent[i]) same = false;
          }
        }
        if (pass == 1 || same) chosen = *it;
      }
    }
    if (chosen < 0) {
      Group grp;
      grp.op = n.op;
      grp.operand = operand;
      chosen = static_cast<int>(groups.size());
      groups.push_back(grp);
      list.push_back(chosen);
    }
    Group& grp = groups[static_cast<std::size_t>(chosen)];
    grp.node[ul] = cur;
    for (std::size_t i = 0; i < 2; ++i) grp.independent[i][ul] = independent[i];
    group_of[ucur] = chosen;
    lane_of[ucur] = lane;
  }
  std::vector<char> vector_group(groups.size(), 0);
  for (std::size_t i = 0; i < groups.size(); ++i) vector_group[i] = groups[i].complete() ? 1 : 0;
  auto in_vector = [&](std::int32_t id) {
    const int grp = group_of[static_cast<std::size_t>(id)];
    return grp >= 0 && vector_group[static_cast<std::size_t>(grp)] != 0;
  };

  // Printing, in schedule order.
  enum State : char { kTodo, kBusy, kDone };
  std::vector<State> node_state(g.size(), kTodo), group_state(groups.size(), kTodo);
  std::vector<std::string> text(g.size()), group_text(groups.size());
  std::ostringstream out;
  int temporaries = 0;
  std::function<void(std::int32_t)> print_node;
  std::function<void(int)> print_group;
  auto scalar_text = [&](std::int32_t id) -> std::string {
    if (in_vector(id)) {
      const int grp = group_of[static_cast<std::size_t>(id)];
      print_group(grp);
      return group_text[static_cast<std::size_t>(grp)] + "[" +
             std::to_string(lane_of[static_cast<std::size_t>(id)]) + "]";
    }
    if (is_leaf(g.node(id))) return leaf_text(g, id);
    print_node(id);
    return text[static_cast<std::size_t>(id)];
  };
  // The fourth lane, never read, repeats the third.
  auto lanes_of = [&](const std::array<std::string, kLanes>& lanes) {
    std::string s = "LaneVector{";
    for (const std::string& l : lanes) s += l + ", ";
    return s + lanes[kLanes - 1] + "}";
  };
  auto operand_text = [&](const Group& grp, std::size_t i) -> std::string {
    const Operand& o = grp.operand[i];
    std::array<std::string, kLanes> lanes;
    if (o.group == -1) {
      const auto& ind = grp.independent[i];
      if (std::all_of(ind.begin(), ind.end(), [&](std::int32_t v) { return v == ind[0]; }))
        return scalar_text(ind[0]);  // the same value in every lane
      for (std::size_t l = 0; l < kLanes; ++l) lanes[l] = scalar_text(ind[l]);
      return lanes_of(lanes);
    }
    const auto uo = static_cast<std::size_t>(o.group);
    if (vector_group[uo] != 0) {
      print_group(o.group);
      if (o.shift == 0) return group_text[uo];
      return "HITFLUX_LANE_ROTATE(" + group_text[uo] + ", " + std::to_string(o.shift) + ")";
    }
    for (std::size_t l = 0; l < kLanes; ++l) {
      lanes[l] = scalar_text(groups[uo].node[(l + static_cast<std::size_t>(o.shift)) % kLanes]);
    }
    return lanes_of(lanes);
  };
  print_node = [&](std::int32_t id) {
    const auto uid = static_cast<std::size_t>(id);
    if (node_state[uid] == kDone) return;
    if (node_state[uid] == kBusy) throw std::logic_error("hitflux-codegen: cyclic lane groups");
    node_state[uid] = kBusy;
    const Node& n = g.node(id);
    // The operands print what they need first, in operand order (two calls as
    // arguments of one function would leave that order to the compiler).
    const std::string a = scalar_text(n.a);
    const std::string b = has_second_operand(n.op) ? scalar_text(n.b) : "";
    const std::string rhs = operation_text(n.op, a, b);
    text[uid] = "v" + std::to_string(temporaries++);
    out << "  const double " << text[uid] << " = " << rhs << ";\n";
    ++counts.scalar;
    node_state[uid] = kDone;
  };
  print_group = [&](int id) {
    const auto uid = static_cast<std::size_t>(id);
    if (group_state[uid] == kDone) return;
    if (group_state[uid] == kBusy) throw std::logic_error("hitflux-codegen: cyclic lane groups");
    group_state[uid] = kBusy;
    const Group& grp = groups[uid];
    std::string rhs;
    if (grp.op == Op::kInput) {
      std::array<std::string, kLanes> lanes;
      for (std::size_t l = 0; l < kLanes; ++l) lanes[l] = leaf_text(g, grp.node[l]);
      rhs = lanes_of(lanes);
    } else {
      const std::string a = operand_text(grp, 0);
      rhs = operation_text(grp.op, a, has_second_operand(grp.op) ? operand_text(grp, 1) : "");
      ++counts.lanes;
    }
    group_text[uid] = "v" + std::to_string(temporaries++);
    out << "  const LaneVector " << group_text[uid] << " = " << rhs << ";\n";
    group_state[uid] = kDone;
  };
  // A group is printed where the schedule reaches its last lane.
  std::vector<std::size_t> position(g.size(), 0);
  for (std::size_t i = 0; i < order.size(); ++i) position[static_cast<std::size_t>(order[i])] = i;
  auto last_lane = [&](const Group& grp) {
    std::int32_t last = grp.node[0];
    for (const std::int32_t l : grp.node) {
      if (position[static_cast<std::size_t>(l)] > position[static_cast<std::size_t>(last)]) last = l;
    }
    return last;
  };
  for (const std::int32_t cur : order) {
    if (!in_vector(cur)) {
      print_node(cur);
      continue;
    }
    const Group& grp = groups[static_cast<std::size_t>(group_of[static_cast<std::size_t>(cur)])];
    if (cur == last_lane(grp)) print_group(group_of[static_cast<std::size_t>(cur)]);
  }
  // All outputs are stored after every input has been read (see emit_statements).
  std::vector<std::string> stores;
  for (const Output& o : outputs)
    stores.push_back("  " + o.lhs + " = " + scalar_text(o.node) + ";\n");
  for (const std::string& st : stores) out << st;
  return out.str();
}

struct FunctionText {
  std::string declaration;  ///< doc comment + declaration inside struct Robot
  std::string definition;   ///< out-of-line definition
};

template <int N>
using SymVector = Eigen::Matrix<Sym, N, 1>;

template <int N>
SymVector<N> inputs(const std::string& group) {
  SymVector<N> v;
  for (int i = 0; i < N; ++i) v(i) = Sym::input(group, i);
  return v;
}

template <int R, int C>
Eigen::Matrix<Sym, R, C> matrix_inputs(const std::string& group) {
  Eigen::Matrix<Sym, R, C> m;
  for (int r = 0; r < R; ++r) {
    for (int c = 0; c < C; ++c) m(r, c) = Sym::input(group, r, c);
  }
  return m;
}

std::string array_literal(const double* v, int n) {
  std::string s = "{";
  for (int i = 0; i < n; ++i) s += (i ? ", " : "") + literal(v[i]);
  return s + "}";
}

/// The N per-joint values, or N times +inf when none are given.
std::string per_joint_literal(const std::vector<double>& values, int n) {
  const std::vector<double> all =
      values.empty() ? std::vector<double>(static_cast<std::size_t>(n),
                                           std::numeric_limits<double>::infinity())
                     : values;
  return array_literal(all.data(), n);
}

template <int N>
std::string chain_literal(const ChainModel<N>& c) {
  std::ostringstream o;
  o << "inline constexpr ::hitflux::ChainModel<" << N << "> kChain{\n    .joints = {{\n";
  for (const JointData& j : c.joints) {
    o << "        {.name = \"" << j.name << "\",\n"
      << "         .child_link = \"" << j.child_link << "\",\n"
      << "         .type = ::hitflux::JointType::"
      << (j.type == JointType::kRevolute ? "kRevolute" : "kPrismatic") << ",\n"
      << "         .origin = {.rotation = " << array_literal(j.origin.rotation.data(), 9)
      << ",\n                    .translation = " << array_literal(j.origin.translation.data(), 3)
      << "},\n"
      << "         .axis = " << array_literal(j.axis.data(), 3) << ",\n"
      << "         .lower = " << literal(j.lower) << ",\n"
      << "         .upper = " << literal(j.upper) << ",\n"
      << "         .velocity = " << literal(j.velocity) << ",\n"
      << "         .effort = " << literal(j.effort) << ",\n"
      << "         .mass = " << literal(j.mass) << ",\n"
      << "         .com = " << array_literal(j.com.data(), 3) << ",\n"
      << "         .inertia = " << array_literal(j.inertia.data(), 6) << "},\n";
  }
  o << "    }},\n    .tool = {.rotation = " << array_literal(c.tool.rotation.data(), 9)
    << ",\n             .translation = " << array_literal(c.tool.translation.data(), 3)
    << "},\n    .gravity = " << array_literal(c.gravity.data(), 3) << ",\n};\n";
  return o.str();
}

/// Names of the parameters in a parameter list ("const A<b, c>& x, D y" -> x, y).
std::vector<std::string> parameter_names(const std::string& params) {
  std::vector<std::string> names;
  int depth = 0;
  std::string current;
  auto finish = [&] {
    const std::size_t end = current.find_last_not_of(' ');
    const std::size_t begin = current.find_last_of(" &*", end) + 1;
    names.push_back(current.substr(begin, end + 1 - begin));
    current.clear();
  };
  for (const char c : params) {
    if (c == '<') ++depth;
    if (c == '>') --depth;
    if (c == ',' && depth == 0) {
      finish();
    } else {
      current += c;
    }
  }
  finish();
  return names;
}

/// `body` preceded by one hitflux::sin_cos call for each joint-vector
/// parameter whose sines or cosines it reads (sin_cos_q.sin[i] for q).
std::string with_sin_cos(const std::string& body, const std::string& params) {
  std::string preamble;
  for (const std::string& p : parameter_names(params)) {
    const std::string name = "sin_cos_" + p;
    if (body.find(name + ".sin[") == std::string::npos &&
        body.find(name + ".cos[") == std::string::npos)
      continue;
    preamble += "  const auto " + name + " = ::hitflux::sin_cos(" + p + ");\n";
  }
  return preamble + body;
}

/// Builds one generated function: `build` runs in a fresh graph and returns the
/// outputs to print. With a `lane_group`, the function is printed twice in the
/// namespace `versions` (on doubles for the baseline ISA, and on LaneVectors
/// over the group's columns, emit_lane_statements, for AVX2 where
/// hitflux/generated_code.hpp enables it) and Robot::name calls the one the
/// loader picked.
FunctionText make_function(const std::string& doc, const std::string& name,
                           const std::string& params,
                           const std::function<std::vector<Output>()>& build,
                           std::size_t& total_operations, const std::string& lane_group = {}) {
  ExpressionGraph graph;
  GraphScope scope(graph);
  const std::vector<Output> outputs = build();
  std::size_t operations = 0;
  const std::string body = with_sin_cos(emit_statements(graph, outputs, operations), params);
  total_operations += operations;
  FunctionText f;
  f.declaration = doc + "  static void " + name + "(" + params + ") noexcept;\n";
  if (lane_group.empty()) {
    f.definition = "// " + std::to_string(operations) +
                   " arithmetic operations.\nHITFLUX_GENERATED_FUNCTION void Robot::" + name + "(" +
                   params + ") noexcept {\n" + body + "}\n";
    return f;
  }
  LaneStatementCounts lanes;
  const std::string lane_body =
      with_sin_cos(emit_lane_statements(graph, outputs, lane_group, lanes), params);
  std::string call;
  for (const std::string& p : parameter_names(params)) call += (call.empty() ? "" : ", ") + p;
  f.definition = "namespace versions {\n\n// " + std::to_string(operations) +
                 " arithmetic operations.\nHITFLUX_BASELINE_VERSION void " + name + "(" + params +
                 ") noexcept {\n" + body + "}\n\n#if HITFLUX_LANE_VERSIONS\n// " +
                 std::to_string(lanes.lanes + lanes.scalar) + " arithmetic operations, " +
                 std::to_string(lanes.lanes) + " of them on the " + std::to_string(kLanes) +
                 " lanes of a LaneVector.\nHITFLUX_LANE_VERSION void " + name + "(" + params +
                 ") noexcept {\n" + lane_body +
                 "}\n#endif\n\n}  // namespace versions\n\nvoid Robot::" + name + "(" + params +
                 ") noexcept { versions::" + name + "(" + call + "); }\n";
  return f;
}

template <typename Derived>
void add_matrix_outputs(std::vector<Output>& out, const std::string& name,
                        const Eigen::MatrixBase<Derived>& m) {
  for (int c = 0; c < m.cols(); ++c) {
    for (int r = 0; r < m.rows(); ++r) {
      out.push_back(
          {name + "(" + std::to_string(r) + ", " + std::to_string(c) + ")", m(r, c).id()});
    }
  }
}

/// Outputs gradient(k) = d scalar / d q(k) for k = 0..N-1 (one reverse pass).
template <int N>
std::vector<Output> gradient_outputs(const Sym& scalar, const SymVector<N>& q) {
  std::vector<std::int32_t> vars;
  for (int k = 0; k < N; ++k) vars.push_back(q(k).id());
  const std::vector<std::int32_t> grad = current_graph().gradient(scalar.id(), vars);
  std::vector<Output> out;
  for (int k = 0; k < N; ++k) {
    out.push_back({"gradient(" + std::to_string(k) + ")", grad[static_cast<std::size_t>(k)]});
  }
  return out;
}

template <int N>
GeneratedFiles emit_impl(const ChainDescription& d, const EmitOptions& options) {
  const ChainModel<N> chain = to_chain_model<N>(d);
  const std::string n = std::to_string(N);
  std::vector<FunctionText> functions;
  std::size_t total_operations = 0;
  using alg::ChainPoses;
  using alg::ChainVelocities;
  using alg::JointTransforms;

  auto kinematics = [&chain](JointTransforms<Sym, N>& X, ChainPoses<Sym, N>& P) {
    alg::joint_transforms(chain, inputs<N>("q"), X);
    alg::forward_kinematics(chain, X, P);
  };

  functions.push_back(make_function(
      "  /// Tool frame in the base frame at q (N): rotation (3 x 3) and position (3, m).\n",
      "tool_pose", "const JointVector& q, Eigen::Matrix3d& rotation, Eigen::Vector3d& position",
      [&] {
        JointTransforms<Sym, N> X;
        ChainPoses<Sym, N> P;
        kinematics(X, P);
        std::vector<Output> out;
        add_matrix_outputs(out, "rotation", P.tool_rotation);
        add_matrix_outputs(out, "position", P.tool_translation);
        return out;
      },
      total_operations));

  functions.push_back(make_function(
      "  /// Geometric Jacobian (6 x N) of the tool point at q (N), base frame, rows\n"
      "  /// [linear; angular].\n",
      "tool_jacobian", "const JointVector& q, Jacobian& jacobian",
      [&] {
        JointTransforms<Sym, N> X;
        ChainPoses<Sym, N> P;
        kinematics(X, P);
        Eigen::Matrix<Sym, 6, N> J;
        alg::tool_jacobian(chain, P, J);
        std::vector<Output> out;
        add_matrix_outputs(out, "jacobian", J);
        return out;
      },
      total_operations));

  functions.push_back(make_function(
      "  /// tool_pose and tool_jacobian in one pass.\n", "tool_pose_and_jacobian",
      "const JointVector& q, Eigen::Matrix3d& rotation, Eigen::Vector3d& position, "
      "Jacobian& jacobian",
      [&] {
        JointTransforms<Sym, N> X;
        ChainPoses<Sym, N> P;
        kinematics(X, P);
        Eigen::Matrix<Sym, 6, N> J;
        alg::tool_jacobian(chain, P, J);
        std::vector<Output> out;
        add_matrix_outputs(out, "rotation", P.tool_rotation);
        add_matrix_outputs(out, "position", P.tool_translation);
        add_matrix_outputs(out, "jacobian", J);
        return out;
      },
      total_operations));

  functions.push_back(make_function(
      "  /// Joint-space mass matrix M(q) (N x N, symmetric), composite-rigid-body algorithm.\n",
      "mass_matrix", "const JointVector& q, MassMatrix& mass",
      [&] {
        JointTransforms<Sym, N> X;
        alg::joint_transforms(chain, inputs<N>("q"), X);
        Eigen::Matrix<Sym, N, N> M;
        alg::mass_matrix(chain, X, M);
        std::vector<Output> out;
        add_matrix_outputs(out, "mass", M);
        return out;
      },
      total_operations));

  functions.push_back(make_function(
      "  /// tool_jacobian and mass_matrix in one pass (what the task-space inertia needs).\n",
      "jacobian_and_mass_matrix", "const JointVector& q, Jacobian& jacobian, MassMatrix& mass",
      [&] {
        JointTransforms<Sym, N> X;
        ChainPoses<Sym, N> P;
        kinematics(X, P);
        Eigen::Matrix<Sym, 6, N> J;
        alg::tool_jacobian(chain, P, J);
        Eigen::Matrix<Sym, N, N> M;
        alg::mass_matrix(chain, X, M);
        std::vector<Output> out;
        add_matrix_outputs(out, "jacobian", J);
        add_matrix_outputs(out, "mass", M);
        return out;
      },
      total_operations));

  functions.push_back(make_function(
      "  /// Gravity torques g(q) (N, N m or N) for the chain's gravity vector.\n",
      "gravity_torques", "const JointVector& q, JointVector& torques",
      [&] {
        JointTransforms<Sym, N> X;
        alg::joint_transforms(chain, inputs<N>("q"), X);
        SymVector<N> tau;
        const SymVector<N> zero = SymVector<N>::Zero();
        alg::inverse_dynamics(chain, X, zero, zero, tau);
        std::vector<Output> out;
        add_matrix_outputs(out, "torques", tau);
        return out;
      },
      total_operations));

  functions.push_back(make_function(
      "  /// Inverse dynamics tau = M(q) qdd + C(q, qd) qd + g(q) (N each), recursive\n"
      "  /// Newton-Euler, no external wrench.\n",
      "inverse_dynamics",
      "const JointVector& q, const JointVector& qd, const JointVector& qdd, JointVector& torques",
      [&] {
        JointTransforms<Sym, N> X;
        alg::joint_transforms(chain, inputs<N>("q"), X);
        SymVector<N> tau;
        alg::inverse_dynamics(chain, X, inputs<N>("qd"), inputs<N>("qdd"), tau);
        std::vector<Output> out;
        add_matrix_outputs(out, "torques", tau);
        return out;
      },
      total_operations));

  functions.push_back(make_function(
      "  /// Partial derivatives dM/dq_k (N matrices N x N) at q (N), differentiated\n"
      "  /// symbolically from mass_matrix.\n",
      "mass_matrix_derivatives", "const JointVector& q, std::array<MassMatrix, " + n + ">& dmass",
      [&] {
        JointTransforms<Sym, N> X;
        const SymVector<N> q = inputs<N>("q");
        alg::joint_transforms(chain, q, X);
        Eigen::Matrix<Sym, N, N> M;
        alg::mass_matrix(chain, X, M);
        std::vector<Output> out;
        ExpressionGraph& g = current_graph();
        for (int k = 0; k < N; ++k) {
          Eigen::Matrix<Sym, N, N> dM;
          for (int c = 0; c < N; ++c) {
            for (int r = 0; r <= c; ++r) {
              dM(r, c) = Sym::from_id(g.derivative(M(r, c).id(), q(k).id()));
              dM(c, r) = dM(r, c);
            }
          }
          add_matrix_outputs(out, "dmass[" + std::to_string(k) + "]", dM);
        }
        return out;
      },
      total_operations));

  functions.push_back(make_function(
      "  /// Partial derivatives dJ/dq_k (N matrices 6 x N) of tool_jacobian at q (N).\n",
      "jacobian_derivatives", "const JointVector& q, std::array<Jacobian, " + n + ">& djacobian",
      [&] {
        JointTransforms<Sym, N> X;
        ChainPoses<Sym, N> P;
        const SymVector<N> q = inputs<N>("q");
        alg::joint_transforms(chain, q, X);
        alg::forward_kinematics(chain, X, P);
        Eigen::Matrix<Sym, 6, N> J;
        alg::tool_jacobian(chain, P, J);
        std::vector<Output> out;
        ExpressionGraph& g = current_graph();
        for (int k = 0; k < N; ++k) {
          Eigen::Matrix<Sym, 6, N> dJ;
          for (int c = 0; c < N; ++c) {
            for (int r = 0; r < 6; ++r)
              dJ(r, c) = Sym::from_id(g.derivative(J(r, c).id(), q(k).id()));
          }
          add_matrix_outputs(out, "djacobian[" + std::to_string(k) + "]", dJ);
        }
        return out;
      },
      total_operations));

  functions.push_back(make_function(
      "  /// Gradient (N) over q of the kinetic energy T = 1/2 qd^T M(q) qd at joint rates\n"
      "  /// qd (N): gradient(k) = 1/2 qd^T (dM/dq_k) qd. One reverse pass over the\n"
      "  /// O(N) velocity recursion.\n",
      "kinetic_energy_gradient",
      "const JointVector& q, const JointVector& qd, JointVector& gradient",
      [&] {
        JointTransforms<Sym, N> X;
        const SymVector<N> q = inputs<N>("q");
        alg::joint_transforms(chain, q, X);
        ChainVelocities<Sym, N> V;
        alg::link_velocities(chain, X, inputs<N>("qd"), V);
        const Sym T = alg::kinetic_energy(chain, V);
        return gradient_outputs<N>(T, q);
      },
      total_operations));

  functions.push_back(make_function(
      "  /// Gradient (N) over q of s(q) = 2 u^T J_v(q) w - w^T M(q) w for a fixed\n"
      "  /// Cartesian vector u (3) and joint vector w (N); J_v is the top three rows of\n"
      "  /// tool_jacobian. With w = M^-1 J_v^T u this is u^T (dA/dq_k) u for the\n"
      "  /// translational mobility A = J_v M^-1 J_v^T, the term that the directional\n"
      "  /// inertia gradient and the Stein-divergence gradient are built from.\n",
      "mobility_gradient",
      "const JointVector& q, const Eigen::Vector3d& u, const JointVector& w, JointVector& gradient",
      [&] {
        JointTransforms<Sym, N> X;
        ChainPoses<Sym, N> P;
        const SymVector<N> q = inputs<N>("q");
        alg::joint_transforms(chain, q, X);
        alg::forward_kinematics(chain, X, P);
        ChainVelocities<Sym, N> V;
        alg::link_velocities(chain, X, inputs<N>("w"), V);
        const alg::Vec3<Sym> tool_velocity = alg::tool_linear_velocity(chain, P, V);
        const Sym T = alg::kinetic_energy(chain, V);
        const Sym s = Sym(2) * inputs<3>("u").dot(tool_velocity) - Sym(2) * T;
        return gradient_outputs<N>(s, q);
      },
      total_operations));

  functions.push_back(make_function(
      "  /// Contracted derivatives of the translational mobility A = J_v M^-1 J_v^T for a\n"
      "  /// joint-rate matrix W (N x 3), for every joint k: jacobian_term[k] (3 x 3) =\n"
      "  /// dJ_v/dq_k W and mass_term[k] (3 x 3, symmetric) = W^T dM/dq_k W, in O(N) from\n"
      "  /// the closed forms of algorithms/mobility_derivatives.hpp (no dM/dq or dJ/dq).\n",
      "translational_mobility_derivative_terms",
      "const JointVector& q, const Eigen::Matrix<double, " + n +
          ", 3>& W, std::array<Eigen::Matrix3d, " + n +
          ">& jacobian_term, std::array<Eigen::Matrix3d, " + n + ">& mass_term",
      [&] {
        JointTransforms<Sym, N> X;
        ChainPoses<Sym, N> P;
        kinematics(X, P);
        Eigen::Matrix<Sym, 6, N> J;
        alg::tool_jacobian(chain, P, J);
        std::array<Eigen::Matrix<Sym, 3, 3>, N> jt, mt;
        alg::mobility_derivative_terms<Sym, N, 3>(chain, X, J, matrix_inputs<N, 3>("W"), jt, mt);
        std::vector<Output> out;
        for (int k = 0; k < N; ++k) {
          add_matrix_outputs(out, "jacobian_term[" + std::to_string(k) + "]",
                             jt[static_cast<std::size_t>(k)]);
          add_matrix_outputs(out, "mass_term[" + std::to_string(k) + "]",
                             mt[static_cast<std::size_t>(k)]);
        }
        return out;
      },
      total_operations));

  functions.push_back(make_function(
      "  /// jacobian_and_mass_matrix, also returning trig (N x 2) = [cos q, sin q] of the\n"
      "  /// revolute joints ((1, 0) for prismatic ones) for translational_inertia_gradient.\n",
      "jacobian_mass_matrix_and_trig",
      "const JointVector& q, Jacobian& jacobian, MassMatrix& mass, Eigen::Matrix<double, " + n +
          ", 2>& trig",
      [&] {
        const SymVector<N> q = inputs<N>("q");
        const alg::JointTrig<Sym, N> trig = alg::joint_trig(chain, q);
        JointTransforms<Sym, N> X;
        ChainPoses<Sym, N> P;
        alg::joint_transforms(chain, q, trig, X);
        alg::forward_kinematics(chain, X, P);
        Eigen::Matrix<Sym, 6, N> J;
        alg::tool_jacobian(chain, P, J);
        Eigen::Matrix<Sym, N, N> M;
        alg::mass_matrix(chain, X, M);
        std::vector<Output> out;
        add_matrix_outputs(out, "jacobian", J);
        add_matrix_outputs(out, "mass", M);
        add_matrix_outputs(out, "trig", trig);
        return out;
      },
      total_operations));

  functions.push_back(make_function(
      "  /// Gradient of the translational task-space inertia: gradient[k] (3 x 3) =\n"
      "  /// dLambda_t/dq_k = W^T dM/dq_k W - E - E^T, E = Lambda dJ_v/dq_k W, for every joint\n"
      "  /// k, given the tool Jacobian and trig at q (N) from jacobian_mass_matrix_and_trig,\n"
      "  /// Lambda = Lambda_t (3 x 3, symmetric; its upper triangle is read) and\n"
      "  /// W = M^-1 J_v^T Lambda (N x 3). O(N), from the closed forms of\n"
      "  /// algorithms/mobility_derivatives.hpp; no forward kinematics.\n",
      "translational_inertia_gradient",
      "[[maybe_unused]] const JointVector& q, const Eigen::Matrix<double, " + n +
          ", 2>& trig, const Jacobian& jacobian, const Eigen::Matrix<double, " + n +
          ", 3>& W, const Eigen::Matrix3d& lambda, std::array<Eigen::Matrix3d, " + n +
          ">& gradient",
      [&] {
        JointTransforms<Sym, N> X;
        alg::joint_transforms(chain, inputs<N>("q"), matrix_inputs<N, 2>("trig"), X);
        alg::Mat3<Sym> lambda;
        for (int r = 0; r < 3; ++r) {
          for (int c = 0; c < 3; ++c)
            lambda(r, c) = Sym::input("lambda", std::min(r, c), std::max(r, c));
        }
        std::array<alg::Mat3<Sym>, N> gradient;
        alg::translational_inertia_gradient<Sym, N>(chain, X, matrix_inputs<6, N>("jacobian"),
                                                    matrix_inputs<N, 3>("W"), lambda, gradient);
        std::vector<Output> out;
        for (int k = 0; k < N; ++k) {
          add_matrix_outputs(out, "gradient[" + std::to_string(k) + "]",
                             gradient[static_cast<std::size_t>(k)]);
        }
        return out;
      },
      total_operations, "W"));

  functions.push_back(make_function(
      "  /// jacobian_mass_matrix_and_trig, also returning the tool pose (rotation 3 x 3,\n"
      "  /// position 3, m) that the same forward kinematics computes.\n",
      "pose_jacobian_mass_matrix_and_trig",
      "const JointVector& q, Eigen::Matrix3d& rotation, Eigen::Vector3d& position, "
      "Jacobian& jacobian, MassMatrix& mass, Eigen::Matrix<double, " +
          n + ", 2>& trig",
      [&] {
        const SymVector<N> q = inputs<N>("q");
        const alg::JointTrig<Sym, N> trig = alg::joint_trig(chain, q);
        JointTransforms<Sym, N> X;
        ChainPoses<Sym, N> P;
        alg::joint_transforms(chain, q, trig, X);
        alg::forward_kinematics(chain, X, P);
        Eigen::Matrix<Sym, 6, N> J;
        alg::tool_jacobian(chain, P, J);
        Eigen::Matrix<Sym, N, N> M;
        alg::mass_matrix(chain, X, M);
        std::vector<Output> out;
        add_matrix_outputs(out, "rotation", P.tool_rotation);
        add_matrix_outputs(out, "position", P.tool_translation);
        add_matrix_outputs(out, "jacobian", J);
        add_matrix_outputs(out, "mass", M);
        add_matrix_outputs(out, "trig", trig);
        return out;
      },
      total_operations));

  functions.push_back(make_function(
      "  /// mobility_gradient (the gradient over q of 2 u^T J_v w - w^T M w) given the\n"
      "  /// tool Jacobian and trig at q (N) from jacobian_mass_matrix_and_trig: O(N),\n"
      "  /// from the closed forms of algorithms/mobility_derivatives.hpp; no forward\n"
      "  /// kinematics.\n",
      "mobility_gradient_from_trig",
      "[[maybe_unused]] const JointVector& q, const Eigen::Matrix<double, " + n +
          ", 2>& trig, const Jacobian& jacobian, const Eigen::Vector3d& u, const JointVector& w, "
          "JointVector& gradient",
      [&] {
        JointTransforms<Sym, N> T;
        alg::joint_transforms(chain, inputs<N>("q"), matrix_inputs<N, 2>("trig"), T);
        SymVector<N> gradient;
        alg::mobility_gradient<Sym, N>(chain, T, matrix_inputs<6, N>("jacobian"), inputs<3>("u"),
                                       inputs<N>("w"), gradient);
        std::vector<Output> out;
        for (int k = 0; k < N; ++k) {
          out.push_back({"gradient(" + std::to_string(k) + ")", gradient(k).id()});
        }
        return out;
      },
      total_operations));

  functions.push_back(make_function(
      "  /// gradient(k) = tr(P dA/dq_k) for the translational mobility A = J_v M^-1 J_v^T,\n"
      "  /// a symmetric P (3 x 3; its upper triangle is read) and X = M^-1 J_v^T (N x 3),\n"
      "  /// given the tool Jacobian and trig at q (N) from jacobian_mass_matrix_and_trig.\n"
      "  /// With P = Lambda_t G Lambda_t this is -tr(G dLambda_t/dq_k), the gradient of a\n"
      "  /// scalar function of Lambda_t with derivative G (the Stein divergence's, eq. 36).\n"
      "  /// O(N), from the closed forms of algorithms/mobility_derivatives.hpp; no\n"
      "  /// forward kinematics.\n",
      "mobility_trace_gradient",
      "[[maybe_unused]] const JointVector& q, const Eigen::Matrix<double, " + n +
          ", 2>& trig, const Jacobian& jacobian, const Eigen::Matrix<double, " + n +
          ", 3>& X, const Eigen::Matrix3d& P, JointVector& gradient",
      [&] {
        JointTransforms<Sym, N> T;
        alg::joint_transforms(chain, inputs<N>("q"), matrix_inputs<N, 2>("trig"), T);
        alg::Mat3<Sym> P;
        for (int r = 0; r < 3; ++r) {
          for (int c = 0; c < 3; ++c) P(r, c) = Sym::input("P", std::min(r, c), std::max(r, c));
        }
        SymVector<N> gradient;
        alg::mobility_trace_gradient<Sym, N>(chain, T, matrix_inputs<6, N>("jacobian"),
                                             matrix_inputs<N, 3>("X"), P, gradient);
        std::vector<Output> out;
        for (int k = 0; k < N; ++k) {
          out.push_back({"gradient(" + std::to_string(k) + ")", gradient(k).id()});
        }
        return out;
      },
      total_operations));

  const std::string& ns = options.cpp_namespace;
  std::ostringstream banner;
  banner << "// Generated by hitflux-codegen " << kGeneratorVersion << " from "
         << options.urdf_file_name << "\n// (SHA-256 " << d.urdf_sha256 << "),\n// chain '"
         << d.base_link << "' -> '" << d.tip_link << "', tool offset xyz "
         << literal(options.chain.tool_xyz.x()) << " " << literal(options.chain.tool_xyz.y()) << " "
         << literal(options.chain.tool_xyz.z()) << " m, rpy " << literal(options.chain.tool_rpy.x())
         << " " << literal(options.chain.tool_rpy.y()) << " " << literal(options.chain.tool_rpy.z())
         << " rad.\n// Do not edit: regenerate with hitflux-codegen (see codegen/README.md); the "
            "build\n"
         << "// fails when this file differs from the generator's output.\n";

  std::ostringstream h;
  h << banner.str()
    << "#pragma once\n\n#include <Eigen/Core>\n#include <array>\n#include <limits>\n"
    << "#include <string_view>\n\n#include \"hitflux/chain_model.hpp\"\n\nnamespace " << ns
    << " {\n\ninline constexpr int kDof = " << N << ";\n\n"
    << "/// Joint frames, axes, limits and lumped inertials of robot '" << d.robot_name
    << "' (URDF units: m, rad, kg).\n"
    << chain_literal(chain) << "\n"
    << "/// The model of '" << options.name
    << "': straight-line code, no loops over joints, no heap.\n"
    << "struct Robot {\n"
    << "  static constexpr int kDof = " << N << ";\n"
    << "  static constexpr std::string_view kName = \"" << options.name << "\";\n"
    << "  static constexpr std::string_view kUrdfSha256 = \"" << d.urdf_sha256 << "\";\n"
    << "  static constexpr std::string_view kGeneratorVersion = \"" << kGeneratorVersion << "\";\n"
    << "  static constexpr std::size_t kGeneratedOperations = " << total_operations << ";\n"
    << "  /// The chain and tool offset this model was generated for (URDF names, m, rad).\n"
    << "  static constexpr std::string_view kUrdfFile = \"" << options.urdf_file_name << "\";\n"
    << "  static constexpr std::string_view kBaseLink = \"" << d.base_link << "\";\n"
    << "  static constexpr std::string_view kTipLink = \"" << d.tip_link << "\";\n"
    << "  static constexpr std::array<double, 3> kToolXyz = "
    << array_literal(options.chain.tool_xyz.data(), 3) << ";\n"
    << "  static constexpr std::array<double, 3> kToolRpy = "
    << array_literal(options.chain.tool_rpy.data(), 3) << ";\n"
    << "  /// Bounds on the commanded joint acceleration (rad/s^2, m/s^2) and jerk\n"
    << "  /// (rad/s^3, m/s^3), from the config file; +inf: none given.\n"
    << "  static constexpr std::array<double, " << N
    << "> kAccelerationLimits = " << per_joint_literal(options.acceleration_limits, N) << ";\n"
    << "  static constexpr std::array<double, " << N
    << "> kJerkLimits = " << per_joint_literal(options.jerk_limits, N) << ";\n"
    << "  using JointVector = Eigen::Matrix<double, " << N << ", 1>;\n"
    << "  using Jacobian = Eigen::Matrix<double, 6, " << N << ">;\n"
    << "  using MassMatrix = Eigen::Matrix<double, " << N << ", " << N << ">;\n"
    << "  static constexpr const ::hitflux::ChainModel<" << N
    << ">& chain() noexcept { return kChain; }\n\n";
  for (const FunctionText& f : functions) h << f.declaration << "\n";
  h << "};\n\n}  // namespace " << ns << "\n";

  std::ostringstream s;
  s << banner.str() << "#include \"hitflux/robots/" << options.name
    << ".hpp\"\n\n#include <cmath>\n\n#include \"hitflux/generated_code.hpp\"\n\nnamespace " << ns
    << " {\n\nusing ::hitflux::LaneVector;\n\n"
    << "// The types of Robot's signatures, for the functions in namespace versions.\n"
    << "namespace versions {\nusing JointVector = Robot::JointVector;\nusing Jacobian = "
       "Robot::Jacobian;\nusing MassMatrix = Robot::MassMatrix;\n}  // namespace versions\n\n";
  for (const FunctionText& f : functions) s << f.definition << "\n";
  s << "}  // namespace " << ns << "\n";
  return {h.str(), s.str()};
}

template <int N>
GeneratedFiles dispatch(const ChainDescription& d, const EmitOptions& o) {
  if constexpr (N > kMaxDof) {
    throw ModelError("hitflux-codegen: " + std::to_string(d.joints.size()) +
                     " degrees of freedom; at most " + std::to_string(kMaxDof) + " are supported");
  } else {
    if (static_cast<int>(d.joints.size()) == N) return emit_impl<N>(d, o);
    return dispatch<N + 1>(d, o);
  }
}

}  // namespace

GeneratedFiles emit_robot(const ChainDescription& chain, const EmitOptions& options) {
  if (chain.joints.empty()) throw ModelError("hitflux-codegen: the chain has no movable joint");
  return dispatch<1>(chain, options);
}

}  // namespace hitflux::codegen
