// The Communicator of a run over MPI ranks (Debian's OpenMPI), built only with RIVULET_MPI.
//
//     rivulet::MpiSession mpi(argc, argv);   // MPI_Init when launched by mpirun, MPI_Finalize at the end
//     if (mpi.active()) { rivulet::MpiCommunicator comm; ... }
#pragma once
#include "parallel/communicator.h"

namespace rivulet {

/// MPI_Init and MPI_Finalize for the lifetime of the object, only when the process was started by an MPI
/// launcher (mpirun sets OMPI_COMM_WORLD_SIZE, PMIX_RANK or PMI_SIZE): a process started on its own runs
/// without touching MPI at all.
class MpiSession {
public:
    /// Initialises MPI (thread level funneled: only the main thread communicates) when launched by mpirun.
    MpiSession(int& argc, char**& argv);
    ~MpiSession();
    MpiSession(const MpiSession&) = delete;
    MpiSession& operator=(const MpiSession&) = delete;
    /// True when MPI was initialised.
    bool active() const { return active_; }
    /// Ends every rank at once with `code` (MPI_Abort), for a failure that only some ranks see.
    static void abort(int code);

private:
    bool active_ = false;
};

/// MPI_COMM_WORLD as a Communicator.
class MpiCommunicator final : public Communicator {
public:
    MpiCommunicator();
    int rank() const override { return rank_; }
    int size() const override { return size_; }
    std::vector<std::vector<char>> exchange(const std::vector<std::vector<char>>& send) override;
    std::vector<double> all_gather(const double* values, size_t count) override;
    std::vector<std::vector<char>> gather(const std::vector<char>& bytes) override;
    void broadcast(std::vector<char>& bytes, int root) override;

private:
    int rank_ = 0;
    int size_ = 1;
};

}  // namespace rivulet
