#pragma once
// What the generic iLQR solver (ilqr.hpp) sees: a problem made of a dynamics model and a cost made of
// terms, in the shape of Crocoddyl's action models (a pure, const model computing values and
// derivatives; the solver's scratch kept apart from it).
//
// A Dynamics type supplies, at compile time, the sizes and types
//   static constexpr int kStates, kControls;
//   using State = Eigen::Matrix<double, kStates, 1>;  using Control = Eigen::Matrix<double, kControls, 1>;
//   using StateMatrix = Eigen::Matrix<double, kStates, kStates>;
//   using ControlMatrix = Eigen::Matrix<double, kControls, kControls>;
//   using ControlJacobian = Eigen::Matrix<double, kStates, kControls>;
// and, as const member functions,
//   State step(const State& x, const Control& u)                             x(t+1) = f(x, u)
//   void derivatives(const State& x, const Control& u, StateMatrix& A, ControlJacobian& B)  df/dx, df/du
// HolonomicArm and DifferentialArm (planning/model) are two; examples/own-robot defines a third.
//
// The cost is J = sum_{t<N} l(t, x_t, u_t) + l_N(x_N), each a sum of CostTerms in a fixed order:
// running terms (t < N), terminal terms (t = N), and node terms, state costs on every node
// t = 0..N (such as keeping clear of an obstacle that moves along a known path).
#include <memory>
#include <type_traits>
#include <vector>

#include <Eigen/Core>

namespace bc {

// The second-order expansion of the cost-to-go at one node, in the Q-function's names:
//   Q(dx, du) ~ Qx^T dx + Qu^T du + 1/2 dx^T Qxx dx + 1/2 du^T Quu du + du^T Qux dx.
// Cost terms add their derivatives into it; at the terminal node Qx and Qxx are V_x and V_xx.
template <class Dynamics>
struct Expansion {
  static constexpr int nx = Dynamics::kStates, nu = Dynamics::kControls;
  Eigen::Matrix<double, nx, 1> Qx;
  Eigen::Matrix<double, nu, 1> Qu;
  Eigen::Matrix<double, nx, nx> Qxx;
  Eigen::Matrix<double, nu, nu> Quu;
  Eigen::Matrix<double, nu, nx> Qux;

  void set_zero() {
    Qx.setZero();
    Qu.setZero();
    Qxx.setZero();
    Quu.setZero();
    Qux.setZero();
  }
};

// One term of a cost. `u` is null at the terminal node (and for node terms at t = N). A term adds
// its gradient and Hessian (or a positive semi-definite approximation of it: Gauss-Newton) into
// `q`; check them with check_derivatives (derivative_check.hpp).
template <class Dynamics>
class CostTerm {
 public:
  using State = typename Dynamics::State;
  using Control = typename Dynamics::Control;
  virtual ~CostTerm() = default;
  virtual double value(int t, const State& x, const Control* u) const = 0;
  virtual void add_derivatives(int t, const State& x, const Control* u, Expansion<Dynamics>& q) const = 0;
  // True when value() is never negative (or NaN for finite input), with the parameters it has now. The
  // solver then knows a partial sum of the cost along a trajectory bounds the whole from below, and
  // stops rolling out a line-search step as soon as that sum rules the step out.
  virtual bool nonnegative() const { return false; }
};

// The terms of a cost, by the nodes they apply to. Not owning: the terms outlive the cost (a planner
// holds them, and changes their parameters, such as a goal, between solves).
template <class Dynamics>
struct Cost {
  using State = typename Dynamics::State;
  using Control = typename Dynamics::Control;
  std::vector<const CostTerm<Dynamics>*> running;   // t = 0..N-1, with u
  std::vector<const CostTerm<Dynamics>*> terminal;  // t = N
  std::vector<const CostTerm<Dynamics>*> nodes;     // t = 0..N, state only

  // l(t, x, u): the running terms, then the node terms, summed in their order.
  double running_value(int t, const State& x, const Control& u) const {
    double l = 0.0;
    for (const auto* term : running) l += term->value(t, x, &u);
    for (const auto* term : nodes) l += term->value(t, x, nullptr);
    return l;
  }
  double terminal_value(int t, const State& x) const {
    double l = 0.0;
    for (const auto* term : terminal) l += term->value(t, x, nullptr);
    return l;
  }
  double node_value(int t, const State& x) const {
    double l = 0.0;
    for (const auto* term : nodes) l += term->value(t, x, nullptr);
    return l;
  }
  // Every term nonnegative (CostTerm::nonnegative).
  bool nonnegative() const {
    for (const auto* list : {&running, &terminal, &nodes}) {
      for (const auto* term : *list) {
        if (!term->nonnegative()) return false;
      }
    }
    return true;
  }
  void add_running_derivatives(int t, const State& x, const Control& u, Expansion<Dynamics>& q) const {
    for (const auto* term : running) term->add_derivatives(t, x, &u, q);
    for (const auto* term : nodes) term->add_derivatives(t, x, nullptr, q);
  }
  void add_terminal_derivatives(int t, const State& x, Expansion<Dynamics>& q) const {
    for (const auto* term : terminal) term->add_derivatives(t, x, nullptr, q);
    for (const auto* term : nodes) term->add_derivatives(t, x, nullptr, q);
  }
};

// The expansion of Q through the dynamics at one node, from V_x, V_xx of the next:
//   Qx = A^T Vx, Qu = B^T Vx, Qxx = A^T Vxx A, Qux = B^T Vxx A, Quu = B^T Vxx B
// (the cost's terms are added afterwards). This generic form forms A and B; a dynamics whose
// Jacobians have structure worth exploiting specialises it (double_integrator.hpp).
template <class Dynamics>
struct DynamicsExpansion {
  static void apply(const Dynamics& f, const typename Dynamics::State& x, const typename Dynamics::Control& u,
                    const typename Dynamics::State& Vx, const typename Dynamics::StateMatrix& Vxx,
                    Expansion<Dynamics>& q) {
    typename Dynamics::StateMatrix A;
    typename Dynamics::ControlJacobian B;
    f.derivatives(x, u, A, B);
    q.Qx.noalias() = A.transpose() * Vx;
    q.Qu.noalias() = B.transpose() * Vx;
    const typename Dynamics::StateMatrix VA = Vxx * A;
    q.Qxx.noalias() = A.transpose() * VA;
    q.Qux.noalias() = B.transpose() * VA;
    q.Quu.noalias() = B.transpose() * (Vxx * B);
  }
};

// A problem for the solver: its dynamics, its cost and the box of the controls.
template <class Dynamics>
struct Problem {
  Dynamics dynamics;
  Cost<Dynamics> cost;
  typename Dynamics::Control lower, upper;  // lower <= u <= upper per axis
};

}  // namespace bc
