// The main of the distributed tests: MPI around GoogleTest. ctest starts it under mpirun with 1 to 4 ranks
// (tests/mpi.cmake); every test is collective and checks its result on every rank.
#include <gtest/gtest.h>

#include "mpi/mpi_communicator.h"

int main(int argc, char** argv) {
    rivulet::MpiSession mpi(argc, argv);
    ::testing::InitGoogleTest(&argc, argv);
    if (mpi.active()) {
        rivulet::MpiCommunicator comm;
        if (comm.rank() != 0) {  // one report: rank 0's (every rank's exit code still counts)
            ::testing::TestEventListeners& listeners = ::testing::UnitTest::GetInstance()->listeners();
            delete listeners.Release(listeners.default_result_printer());
        }
    }
    return RUN_ALL_TESTS();
}
