// The list of built-in pressure solvers. Each solver file defines one `*_solver_entry()` function; add a
// solver by adding its line here.
#include "solvers/pressure_solver.h"

namespace rivulet {

SolverEntry wcsph_solver_entry();
SolverEntry pcisph_solver_entry();
SolverEntry iisph_solver_entry();
SolverEntry dfsph_solver_entry();
SolverEntry pbf_solver_entry();

const std::vector<SolverEntry>& solver_registry() {
    static const std::vector<SolverEntry> entries = {
        wcsph_solver_entry(),
        pcisph_solver_entry(),
        iisph_solver_entry(),
        dfsph_solver_entry(),
        pbf_solver_entry(),
    };
    return entries;
}

const SolverEntry* find_solver(const std::string& name) {
    for (const SolverEntry& e : solver_registry())
        if (name == e.name) return &e;
    return nullptr;
}

std::vector<std::string> solver_names() {
    std::vector<std::string> names;
    for (const SolverEntry& e : solver_registry()) names.emplace_back(e.name);
    return names;
}

std::string solver_description(const std::string& name) {
    const SolverEntry* e = find_solver(name);
    return e ? e->description : "";
}

}  // namespace rivulet
