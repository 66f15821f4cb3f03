#pragma once
// Every field of every topic type, by name, for the logger's tables and CSV export and for
// gustguard-top: visit(msg, f) calls f(name, value) with name a const std::string& and value an
// std::int64_t, a double or an std::string, in declaration order, arrays flattened as name_i
// (plans: x_<step>_<state>); visit_mut(msg, f) calls f(name, field) with the same names, field a
// reference to the member, for reading rows back into samples (assign below). The tables are
// generated from idl/gustguard_topics.idl at build time (cmake/idl_fields.py: naming rules
// there); fields::Info<Msg> describes a type's members and columns.
#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <tuple>
#include <type_traits>
#include <variant>

#include "gustguard_topics_fields.hpp"

namespace gustguard::dds::fields {

// A column's value as visit() gives it.
using Value = std::variant<std::int64_t, double, std::string>;

// Sets a field of visit_mut() from a column's value: a number into an integer, boolean or
// floating-point field (converted as static_cast does), a string into a char array (cut to its
// size, NUL-padded). Any other pairing leaves the field as it is and returns false.
template <class T>
bool assign(T& field, const Value& v) {
  return std::visit(
      [&](const auto& x) {
        using X = std::decay_t<decltype(x)>;
        if constexpr (std::is_arithmetic_v<T> && std::is_arithmetic_v<X>) {
          field = static_cast<T>(x);
          return true;
        } else {
          return false;
        }
      },
      v);
}
template <std::size_t N>
bool assign(std::array<char, N>& field, const Value& v) {
  const auto* s = std::get_if<std::string>(&v);
  if (s == nullptr) return false;
  field.fill('\0');
  std::copy_n(s->begin(), std::min(N, s->size()), field.begin());
  return true;
}

// True if Msg's members in the IDL are exactly `names`, in this order. Code that handles a type
// member by member (conversions, validation) states the members it handles with it in a
// static_assert, so that a member added to the IDL, or removed, fails the build there.
template <class Msg, std::size_t N>
constexpr bool members_are(const std::string_view (&names)[N]) {
  constexpr auto& m = Info<Msg>::kMembers;
  if (N != m.size()) return false;
  for (std::size_t i = 0; i < N; ++i) {
    if (names[i] != m[i]) return false;
  }
  return true;
}

// The number of elements of a fixed array member, from its accessor: extent<decltype(m.u())>.
template <class A>
inline constexpr std::size_t extent = std::tuple_size_v<std::remove_cvref_t<A>>;

}  // namespace gustguard::dds::fields
