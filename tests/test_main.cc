// The project's GoogleTest main (STYLE.md 8, after COLMAP's gtest_main): fixes the random seed
// so that every run of the suite draws the same numbers, whatever the order of the tests.
#include <gtest/gtest.h>

#include <cstdlib>

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ::testing::GTEST_FLAG(random_seed) = 20050704;
  std::srand(20050704);
  return RUN_ALL_TESTS();
}
