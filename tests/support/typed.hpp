// Typed-test lists derived from the registry tuples, so a new method or kernel is tested automatically.
#pragma once

#include <gtest/gtest.h>

#include <tuple>

#include "kernels/kernels.hpp"
#include "methods/registry.hpp"

namespace spsph::testing_support {

template <class Tuple>
struct ToTypes;
template <class... T>
struct ToTypes<std::tuple<T...>> {
  using type = ::testing::Types<T...>;
};

/// A (method or kernel, dimension) pair as one test type.
template <class T, int D>
struct WithDim {
  using Type = T;
  static constexpr int dim = D;
};

template <class Tuple>
struct AcrossDims;
template <class... T>
struct AcrossDims<std::tuple<T...>> {
  using type = ::testing::Types<WithDim<T, 1>..., WithDim<T, 2>..., WithDim<T, 3>...>;
};

using MethodTypes = ToTypes<AllMethods>::type;
using KernelsAcrossDims = AcrossDims<AllKernels>::type;
using MethodsAcrossDims = AcrossDims<AllMethods>::type;

}  // namespace spsph::testing_support
