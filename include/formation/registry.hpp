#pragma once
/// \file registry.hpp
/// The library's position controllers, in one list: their names (`C::name`, as in scenario
/// files, CSVs and the Python module), types and traits. The program, the batch runner, the
/// Python module, the fuzzers, the tests and the benchmarks all take them from here.
///
///   forEachController<double>([](auto tag) { using C = typename decltype(tag)::type; ... });
///   visitController<double>("bsmc_dob", [](auto tag) { ... });   // false: no such controller
///
/// The first four are the paper's comparison (`PaperControllers`), the set a scenario that
/// names no controllers runs; the robust two run only when named.
///
/// ## A controller's traits (`ControllerTraits<C>`)
/// What the program needs of a controller besides its law (position_loop.hpp):
///   - `gains`: the sections of a scenario's `gains:` its parameters are made from, in order;
///   - `params(g)`: its `C::Params` from a holder of those sections (the program's scenario:
///     members `position_gains` (gains.position), `rbf`, `rbf_robust`, `dob`, `smc`, `mpc`);
///   - `has_estimator`: whether its `D_hat` is an estimate (`C::has_estimator`);
///   - `stepWeight(p)`: what one of its steps costs in closed-form steps (1; an mpc step its
///     QP's worst case), for the program's work budget;
///   - `pilot_budget`: how many times a closed-form law's share of the budget's pilot flight it
///     may take (an iterative law's typical step is far below the worst case it is counted at).
/// The library's controllers have theirs below. Any other controller type gets the primary
/// template, which takes `C::gains` and `C::params(g)` from the type itself and the rest at
/// their closed-form values (`C::stepWeight` and `C::pilot_budget` when it has them).
///
/// ## Controllers of a test build
/// With `FORMATION_TEST_CONTROLLERS` defined (CMake: -DFORMATION_TEST_CONTROLLERS=ON, the
/// default of a build with the tests), `formation_test_controllers.hpp` (tests/controllers/)
/// is included here and the list `TestControllers<Scalar>` it defines follows the library's
/// in `AllControllers`: the program, the batch, the Python module and the tests fly them as
/// any other. A build without the option (pip's, a consumer's) has exactly the library's six.

#include <array>
#include <cstddef>
#include <cstring>
#include <type_traits>
#include <utility>

#include "formation/bsmc_position.hpp"
#include "formation/disturbance_observer.hpp"
#include "formation/mpc_position.hpp"
#include "formation/rbf_bsmc.hpp"
#include "formation/robust_rbf.hpp"
#include "formation/smc_position.hpp"

namespace formation {

/// A list of controller types.
template <class... Cs> struct ControllerList { static constexpr std::size_t size = sizeof...(Cs); };

/// A controller type passed by value to a visitor.
template <class C> struct ControllerTag { using type = C; };

namespace detail {
template <class C, class = void> struct StepWeightOf {
  static long double of(const typename C::Params&) { return 1; }
};
template <class C> struct StepWeightOf<
    C, std::void_t<decltype(C::stepWeight(std::declval<const typename C::Params&>()))>> {
  static long double of(const typename C::Params& p) { return C::stepWeight(p); }
};
template <class C, class = void> struct PilotBudgetOf { static constexpr long double value = 1; };
template <class C> struct PilotBudgetOf<C, std::void_t<decltype(C::pilot_budget)>> {
  static constexpr long double value = C::pilot_budget;
};
}  // namespace detail

/// A controller's traits (file comment). The primary template: a controller type that says
/// its own gains sections and parameter assembly (`C::gains`, `C::params(g)`).
template <class C> struct ControllerTraits {
  static constexpr auto gains = C::gains;
  template <class Gains> static typename C::Params params(const Gains& g) { return C::params(g); }
  static constexpr bool has_estimator = C::has_estimator;
  static long double stepWeight(const typename C::Params& p) {
    return detail::StepWeightOf<C>::of(p);
  }
  static constexpr long double pilot_budget = detail::PilotBudgetOf<C>::value;
};

/// A closed-form law: one step costs one step, its share of the pilot's budget is one share.
template <class C> struct ClosedFormTraits {
  static constexpr bool has_estimator = C::has_estimator;
  static long double stepWeight(const typename C::Params&) { return 1; }
  static constexpr long double pilot_budget = 1;
};

/// rbf_bsmc: gains.position and gains.rbf.
template <class Scalar> struct ControllerTraits<RbfBsmcController<Scalar>>
    : ClosedFormTraits<RbfBsmcController<Scalar>> {
  static constexpr std::array<const char*, 2> gains{"position", "rbf"};
  template <class G> static typename RbfBsmcController<Scalar>::Params params(const G& g) {
    return {g.position_gains, g.rbf};
  }
};
/// bsmc: gains.position.
template <class Scalar> struct ControllerTraits<BsmcPositionController<Scalar>>
    : ClosedFormTraits<BsmcPositionController<Scalar>> {
  static constexpr std::array<const char*, 1> gains{"position"};
  template <class G> static typename BsmcPositionController<Scalar>::Params params(const G& g) {
    return g.position_gains;
  }
};
/// smc: gains.smc.
template <class Scalar> struct ControllerTraits<SmcPositionController<Scalar>>
    : ClosedFormTraits<SmcPositionController<Scalar>> {
  static constexpr std::array<const char*, 1> gains{"smc"};
  template <class G> static typename SmcPositionController<Scalar>::Params params(const G& g) {
    return g.smc;
  }
};
/// mpc: gains.mpc. A step counted at its QP's worst case: 1 + 3 axes x max_iterations x
/// (horizon^3 / 3 + 4 horizon^2) / 2000 closed-form steps (a box-QP iteration is a Cholesky of
/// the free set and a few gradient and line-search products, qp_box.hpp; a closed-form step is
/// about 2000 such operations), 321 for the defaults. With the warm start a step is about 1/50
/// of that: its pilot may take 64 shares.
template <class Scalar> struct ControllerTraits<MpcPositionController<Scalar>> {
  static constexpr std::array<const char*, 1> gains{"mpc"};
  template <class G> static typename MpcPositionController<Scalar>::Params params(const G& g) {
    return g.mpc;
  }
  static constexpr bool has_estimator = MpcPositionController<Scalar>::has_estimator;
  static long double stepWeight(const typename MpcPositionController<Scalar>::Params& p) {
    const long double n = p.horizon;
    return 1 +
           3.0L * static_cast<long double>(p.max_iterations) * (n * n * n / 3 + 4 * n * n) / 2000;
  }
  static constexpr long double pilot_budget = 64;
};
/// rbf_bsmc_robust: gains.position and gains.rbf_robust.
template <class Scalar> struct ControllerTraits<RbfBsmcRobustController<Scalar>>
    : ClosedFormTraits<RbfBsmcRobustController<Scalar>> {
  static constexpr std::array<const char*, 2> gains{"position", "rbf_robust"};
  template <class G> static typename RbfBsmcRobustController<Scalar>::Params params(const G& g) {
    return {g.position_gains, g.rbf_robust};
  }
};
/// bsmc_dob: gains.position and gains.dob.
template <class Scalar> struct ControllerTraits<BsmcDobController<Scalar>>
    : ClosedFormTraits<BsmcDobController<Scalar>> {
  static constexpr std::array<const char*, 2> gains{"position", "dob"};
  template <class G> static typename BsmcDobController<Scalar>::Params params(const G& g) {
    return {g.position_gains, g.dob};
  }
};

/// The paper's four, in the order of its comparison: the default set.
template <class Scalar> using PaperControllers =
    ControllerList<RbfBsmcController<Scalar>, BsmcPositionController<Scalar>,
                   SmcPositionController<Scalar>, MpcPositionController<Scalar>>;

/// The library's controllers: the paper's four, then the robust ones.
template <class Scalar> using LibraryControllers =
    ControllerList<RbfBsmcController<Scalar>, BsmcPositionController<Scalar>,
                   SmcPositionController<Scalar>, MpcPositionController<Scalar>,
                   RbfBsmcRobustController<Scalar>, BsmcDobController<Scalar>>;

}  // namespace formation

#ifdef FORMATION_TEST_CONTROLLERS
#include "formation_test_controllers.hpp"  // defines formation::TestControllers<Scalar>
#else
namespace formation {
/// The controllers of a test build (file comment): none in this one.
template <class Scalar> using TestControllers = ControllerList<>;
}  // namespace formation
#endif

namespace formation {

namespace detail {
template <class A, class B> struct JoinLists;
template <class... As, class... Bs> struct JoinLists<ControllerList<As...>, ControllerList<Bs...>> {
  using type = ControllerList<As..., Bs...>;
};
}  // namespace detail

/// Every controller of this build: the library's, then a test build's (file comment).
template <class Scalar> using AllControllers =
    typename detail::JoinLists<LibraryControllers<Scalar>, TestControllers<Scalar>>::type;

namespace detail {
template <class F, class... Cs> void forEach(ControllerList<Cs...>, F& f) {
  (f(ControllerTag<Cs>{}), ...);
}
template <class F, class... Cs> bool visit(ControllerList<Cs...>, const char* name, F& f) {
  return ((std::strcmp(name, Cs::name) == 0 ? (f(ControllerTag<Cs>{}), true) : false) || ...);
}
}  // namespace detail

/// Calls f(ControllerTag<C>{}) for every controller C of `List`, in order.
template <class Scalar, class List = AllControllers<Scalar>, class F>
void forEachController(F&& f) {
  detail::forEach(List{}, f);
}

/// Calls f(ControllerTag<C>{}) for the controller of `List` named `name`; false when none is.
template <class Scalar, class List = AllControllers<Scalar>, class F>
bool visitController(const char* name, F&& f) {
  return detail::visit(List{}, name, f);
}

/// Whether `name` is a controller of `List`.
template <class Scalar, class List = AllControllers<Scalar>> bool isController(const char* name) {
  return visitController<Scalar, List>(name, [](auto) {});
}

}  // namespace formation
