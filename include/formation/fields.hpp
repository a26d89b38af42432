#pragma once
/// \file fields.hpp
/// Field tables: each parameter struct's scenario keys said once. Next to a struct, a
/// `fields(Tag<Struct>)` function returns a `constexpr` tuple of Field entries, one per key:
/// the key as in the scenario file, the member, its rule (a NumberRule for a number or a
/// 3-vector, an IntegerRule for an integer, NoRule for a flag or a choice), its unit and a
/// one-line description. Everything that handles the key works from that one line: the
/// scenario loader reads it (and suggests it for an unknown key), the echo writes it,
/// validate.hpp checks it, the Python module binds it (attribute and docstring with unit and
/// default) and docs/INTERFACES.md's key tables are generated from it.
///
///   template <class Scalar> struct MyGains { Scalar k = 2; int n = 4; bool on = false; };
///   template <class Scalar> constexpr auto fields(Tag<MyGains<Scalar>>) {
///     using S = MyGains<Scalar>;
///     return std::make_tuple(
///         field("k", &S::k, rules::positive, "1/s", "proportional gain"),
///         field("n", &S::n, rules::rbf_neurons, "", "number of neurons"),
///         field("on", &S::on, "", "use the bound"));
///   }
///   // then: forEachField(Tag<MyGains<double>>{}, [&](const auto& f) { ... f.key, g.*f.member ... });
///   //       validateFields("gains.my", g)  (validate.hpp's rule of every field, in table order)
///
/// A key added to a section after others should be marked `.echoWhenSet()`: the echo then
/// writes it only when it differs from the struct's default, so every existing scenario's echo
/// stays byte-identical. `.echoAfter(KEY)` moves a key in the echo (only there) to right after
/// KEY; `.named(NAME)` gives a member whose name is not its key (Python binds it as NAME).
///
/// A field marked `.byHand()` (a choice, an `auto` value, a key whose presence or rule depends
/// on another key) is listed (keys, docs, Python) but read, written and checked by code written
/// beside the table. Rules that tie fields together stay written by hand too.
///
/// Plain C++17: no macros, no allocation, no exceptions; the tables are constant expressions.

#include <cmath>
#include <cstddef>
#include <tuple>
#include <type_traits>
#include <utility>

namespace formation {

/// A rule for one number: the range for messages ("> 0") and the test; `expected` is the
/// library's text for it ("a number > 0", validate.hpp's messages).
struct NumberRule {
  const char* range;
  bool (*test)(double);
  const char* expected = nullptr;
  bool infinite =
      false;  ///< the loader also reads +infinity (.inf in a file: no limit) and the echo writes it
  bool operator()(double v) const { return test(v); }
};

/// The range of an integer key, checked on the 64-bit value before it is narrowed.
struct IntegerRule {
  long long min, max;
  const char* expected;  ///< "an integer from MIN to MAX"
  bool operator()(long long v) const { return v >= min && v <= max; }
};

/// The rule of a field that has none: a flag (true or false) or a choice read by hand.
struct NoRule {};

namespace rules {
inline bool isPositive(double v) { return std::isfinite(v) && v > 0; }
inline bool isNonnegative(double v) { return std::isfinite(v) && v >= 0; }
inline bool isFinite(double v) { return std::isfinite(v); }
inline bool isMomentum(double v) { return v >= 0 && v < 1; }
inline bool isTilt(double v) { return v > 0 && v < M_PI / 2; }
inline bool isAltitude(double v) { return v > 0 && v <= 304.8; }
inline bool isPositiveOrInfinite(double v) { return v > 0; }  // NaN: false

inline constexpr NumberRule positive{"> 0", &isPositive, "a number > 0"};
inline constexpr NumberRule nonnegative{">= 0", &isNonnegative, "a number >= 0"};
inline constexpr NumberRule finite{"", &isFinite, "a finite number"};
inline constexpr NumberRule momentum{"in [0, 1)", &isMomentum,
                                     "a number in [0, 1)"};  ///< gains.rbf.beta
inline constexpr NumberRule tilt{"in (0, pi/2) rad", &isTilt,
                                 "a number in (0, pi/2) rad"};  ///< vehicle.max_tilt
inline constexpr NumberRule dryden_altitude{
    "in (0, 304.8] m (the low-altitude model, h <= 1000 ft)", &isAltitude,
    "a number in (0, 304.8] m"};
/// A limit that may be none: > 0, or +infinity (.inf in a file: no limit).
inline constexpr NumberRule positive_or_none{"> 0 (.inf: none)", &isPositiveOrInfinite,
                                             "a number > 0 (.inf: none)", true};

inline constexpr IntegerRule attitude_substeps{1, 10000, "an integer from 1 to 10000"};
inline constexpr IntegerRule rbf_neurons{
    1, 100000, "an integer from 1 to 100000"};  ///< gains.rbf(_robust).neurons
inline constexpr IntegerRule mpc_horizon{1, 1000, "an integer from 1 to 1000"};
inline constexpr IntegerRule mpc_max_iterations{1, 1000000, "an integer from 1 to 1000000"};
}  // namespace rules

/// Names a parameter struct for overload lookup: `fields(Tag<BsmcPositionGains<double>>{})`.
template <class S> struct Tag { using type = S; };

/// One key of a parameter struct: `Struct::*member` read from and written to `key`.
template <class S, class M, class Rule> struct Field {
  using Struct = S;
  using Member = M;
  using RuleType = Rule;
  const char* key;          ///< the key in its section, "c1"
  M S::*member;             ///< &BsmcPositionGains<double>::c1
  Rule rule;                ///< what a value must be
  const char* unit;         ///< "m/s^2"; "" when it has none
  const char* description;  ///< one line: "switching gain, eq. 13"
  const char* expected;   ///< validate.hpp's text when it differs from the rule's ("3 numbers > 0")
  bool by_hand;           ///< read, written and checked by hand beside the table (file comment)
  bool required = false;  ///< the loader refuses a section without it
  bool per_axis = false;  ///< a 3-vector that may also be given as one number for all three axes
  bool echo_when_set =
      false;  ///< the echo writes it only when it differs from the struct's default
  const char* attribute =
      nullptr;  ///< the C++ member's and Python attribute's name when it is not the key
  const char* echo_after =
      nullptr;  ///< the echo writes it right after this key rather than in table order
  bool unset_default =
      false;  ///< the struct's default means "not set": validate.hpp passes it, the echo leaves it out

  /// The same field with validate.hpp's text for a bad value ("3 numbers >= 0 (N s/m)").
  constexpr Field expecting(const char* text) const {
    Field f = *this;
    f.expected = text;
    return f;
  }
  /// The same field read, written and checked by code beside the table.
  constexpr Field byHand() const {
    Field f = *this;
    f.by_hand = true;
    return f;
  }
  /// The same field, required in its section.
  constexpr Field requiredKey() const {
    Field f = *this;
    f.required = true;
    return f;
  }
  /// The same 3-vector field, also given as one number for all three axes.
  constexpr Field perAxis() const {
    Field f = *this;
    f.per_axis = true;
    return f;
  }
  /// The same field, written by the echo only when its value is not the struct's default: a
  /// key added to a section keeps the echo of every scenario without it unchanged.
  constexpr Field echoWhenSet() const {
    Field f = *this;
    f.echo_when_set = true;
    return f;
  }
  /// The same field, whose member (and Python attribute) is `member_name` rather than its key
  /// (plant.ground is GroundParams::enabled).
  constexpr Field named(const char* member_name) const {
    Field f = *this;
    f.attribute = member_name;
    return f;
  }
  /// The same field, written by the echo right after the key `key` of the same table: the
  /// echo's order where it differs from the table's (the loader's key list, which its messages
  /// give, keeps the table's).
  constexpr Field echoAfter(const char* previous) const {
    Field f = *this;
    f.echo_after = previous;
    return f;
  }
  /// The same field, whose struct default means "not set" (plant.mass 0: the vehicle's):
  /// validate.hpp checks the rule only on another value, the echo writes it only when set
  /// (echoWhenSet), and the loader holds a value given in the file to the rule (0 is refused).
  constexpr Field unsetByDefault() const {
    Field f = *this;
    f.unset_default = true;
    f.echo_when_set = true;
    return f;
  }
  /// The name of the C++ member and Python attribute: `attribute` when set, else the key.
  constexpr const char* name() const { return attribute ? attribute : key; }
  /// validate.hpp's text for a bad value.
  constexpr const char* expectedText() const {
    if (expected) return expected;
    if constexpr (std::is_same_v<Rule, NoRule>)
      return "";
    else
      return rule.expected;
  }
};

/// A number or 3-vector field with a NumberRule.
template <class S, class M>
constexpr Field<S, M, NumberRule> field(const char* key, M S::*member, NumberRule rule,
                                        const char* unit, const char* description) {
  return {key, member, rule, unit, description, nullptr, false};
}
/// An integer field with an IntegerRule.
template <class S, class M>
constexpr Field<S, M, IntegerRule> field(const char* key, M S::*member, IntegerRule rule,
                                         const char* unit, const char* description) {
  return {key, member, rule, unit, description, nullptr, false};
}
/// A field without a rule of its own: a flag, or a choice (an enum) read by hand.
template <class S, class M> constexpr Field<S, M, NoRule> field(const char* key, M S::*member,
                                                                const char* unit,
                                                                const char* description) {
  return {key, member, NoRule{}, unit, description, nullptr, false};
}

/// Calls `visit(field)` for each field of the table of `S`, in table order.
template <class S, class V> constexpr void forEachField(Tag<S> tag, V&& visit) {
  std::apply([&](const auto&... f) { (visit(f), ...); }, fields(tag));
}

/// The number of fields of the table of `S`.
template <class S> constexpr std::size_t fieldCount(Tag<S> tag = {}) {
  return std::tuple_size<std::decay_t<decltype(fields(tag))>>::value;
}

/// Calls `visit(field, s.*field.member)` for each field of `s`'s table (the member by reference,
/// const when `s` is).
template <class S, class V> void visitFields(S& s, V&& visit) {
  forEachField(Tag<std::remove_const_t<S>>{}, [&](const auto& f) { visit(f, s.*f.member); });
}

/// Whether a member type is a 3-vector (an Eigen fixed-size vector of 3: .size() == 3 and [k]).
template <class M, class = void> struct IsFieldVector : std::false_type {};
template <class M>
struct IsFieldVector<M, std::enable_if_t<M::RowsAtCompileTime == 3 && M::ColsAtCompileTime == 1>>
    : std::true_type {};

/// Whether a member is a value the glue compares with its default (a number, a flag, a choice or
/// a 3-vector); a list or a struct (a field written by hand) is not.
template <class M> inline constexpr bool kComparableField =
    std::is_arithmetic_v<M> || std::is_enum_v<M> || IsFieldVector<M>::value;

}  // namespace formation
