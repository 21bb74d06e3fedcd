#include "contactplan/opt/conic_problem.h"

namespace contactplan::opt {

int ConeSpec::rows() const {
  int m = zero + nonnegative;
  for (int k : second_order) m += k;
  for (int k : rotated) m += k;
  for (int p : psd) m += p * (p + 1) / 2;
  return m;
}

}  // namespace contactplan::opt
