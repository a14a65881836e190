#pragma once
// The ranks of a data-parallel training job and the three collectives the trainer
// needs. One process is a job of one rank (singleProcess(): every call is a copy or
// nothing), so the trainer has one code path; MPI (mpi_communicator.h) and the tests'
// in-process ranks implement the same interface.
#include <string>

namespace sparring {

class Communicator {
 public:
  virtual ~Communicator() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  // Sums n doubles over the ranks, in place. Every rank receives the same bits only
  // where the reduction order is the same on each (always for 2 ranks); the trainer
  // broadcasts rank 0's parameters after each iteration so no drift accumulates.
  virtual void sum(double* data, long n) = 0;
  // Every rank's n doubles, concatenated in rank order into out (n * size()).
  virtual void gather(const double* data, long n, double* out) = 0;
  // Rank 0's n doubles to every rank.
  virtual void broadcast(double* data, long n) = 0;
  // Rank 0's text to every rank.
  virtual void broadcast(std::string& text) = 0;
  bool root() const { return rank() == 0; }
};

// A job of one rank.
Communicator& singleProcess();

}  // namespace sparring
