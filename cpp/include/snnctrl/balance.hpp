// Power-of-two diagonal scalings that make a problem's numbers independent of its units.
#pragma once
#include "snnctrl/types.hpp"

namespace snnctrl {

// The power of two nearest to x > 0 (1 for x <= 0 or not finite). Scaling by it is exact
// in binary floating point: the scaled problem is the same problem, not a rounded one.
double nearest_power_of_two(double x);

// Diagonal d (powers of two) such that the Hamiltonian-structured matrices
//   A' = D^-1 A D,  G' = D^-1 G D^-1,  Q' = D Q D     (D = diag(d))
// have rows and columns of similar size (Osborne's iteration on the pairs of rows and
// columns that one state scaling moves; G = Q = 0 balances A alone). This is the state
// scaling x = D x' of a Riccati problem: a change of state units undoes itself here.
Vec riccati_balance(const Mat& A, const Mat& G, const Mat& Q);

// (D^-1 A D, D^-1 B) with D = riccati_balance(A, B B^T, 0) and the columns of B scaled to
// the size of A: the PBH rank of (A, B) is unchanged (exact scalings), its numbers are
// those of a well-scaled problem.
struct BalancedPair {
  Mat A, B;
};
BalancedPair balance_pair(const Mat& A, const Mat& B);

}  // namespace snnctrl
