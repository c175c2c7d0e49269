#include <gtest/gtest.h>

#include "tsao/tsao.h"

TEST(Halton, FirstEightBase3Terms) {
  const float expected[8] = {1.0f / 3, 2.0f / 3, 1.0f / 9, 4.0f / 9, 7.0f / 9, 2.0f / 9, 5.0f / 9, 8.0f / 9};
  for (unsigned i = 0; i < 8; ++i) {
    EXPECT_FLOAT_EQ(tsao::radicalInverse3(i + 1), expected[i]) << "term " << i + 1;
  }
}
