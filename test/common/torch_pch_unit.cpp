// The one source of pwclo_test_torch_pch (test/CMakeLists.txt): the program that builds the
// precompiled libtorch header the nn/ and train/ tests reuse. It does nothing.
int main() {
  return 0;
}
