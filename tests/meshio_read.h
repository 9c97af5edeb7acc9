// meshio (the system Python's, /usr/bin/python3) as an independent reader
// of the mesh files vtm writes: the points, the cells by block, their refs
// and cell data, and the field data (Gmsh's physical names).
#pragma once

#include <doctest/doctest.h>

#include <cstdint>
#include <cstdlib>
#include <map>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "tests/cli_run.h"

namespace vtm_test {

// True when /usr/bin/python3 can import meshio.
inline bool have_meshio() {
  return run_command("/usr/bin/python3 -c 'import meshio' >/dev/null 2>&1").exit_code == 0;
}

// What meshio read from one file.
struct MeshioBlock {
  std::string type;
  std::vector<uint32_t> cells;  // flat, 0-based
  std::vector<int> refs;        // medit:ref / gmsh:physical / tetgen:ref, if any
  std::map<std::string, std::vector<double>> data;
};
struct MeshioMesh {
  std::vector<double> points;
  std::vector<MeshioBlock> blocks;
  // field_data (Gmsh's $PhysicalNames): name -> (tag, dimension).
  std::map<std::string, std::pair<int, int>> names;
  // All blocks of one type, concatenated.
  std::vector<uint32_t> cells(const std::string& type, std::vector<int>* refs = nullptr) const {
    std::vector<uint32_t> c;
    for (const MeshioBlock& b : blocks)
      if (b.type == type) {
        c.insert(c.end(), b.cells.begin(), b.cells.end());
        if (refs) refs->insert(refs->end(), b.refs.begin(), b.refs.end());
      }
    return c;
  }
  std::vector<double> data(const std::string& type, const std::string& name) const {
    std::vector<double> d;
    for (const MeshioBlock& b : blocks)
      if (b.type == type && b.data.count(name))
        d.insert(d.end(), b.data.at(name).begin(), b.data.at(name).end());
    return d;
  }
};

inline const char* const kMeshioScript = R"PY(
import sys, meshio
for f in sys.argv[1:]:
    m = meshio.read(f)
    print("FILE", f)
    for p in m.points:
        print("P", repr(float(p[0])), repr(float(p[1])), repr(float(p[2])))
    for i, b in enumerate(m.cells):
        print("CELLS", b.type, len(b.data))
        for c in b.data:
            print("C", *[int(x) for x in c])
        for name in ("medit:ref", "gmsh:physical", "tetgen:ref"):
            if name in m.cell_data:
                print("R", *[int(x) for x in m.cell_data[name][i]])
        for name in ("radius_ratio", "min_dihedral", "region"):
            if name in m.cell_data:
                print("D", name, *[repr(float(x)) for x in m.cell_data[name][i]])
    for name, (tag, dim) in sorted(m.field_data.items()):
        print("F", name, int(tag), int(dim))
print("DONE")
)PY";

// Reads the files with meshio; fails the test when python or meshio fails.
inline std::map<std::string, MeshioMesh> meshio_read(const std::vector<std::string>& files,
                                                     const std::string& dir) {
  const std::string script = dir + "/read.py";
  write_file(script, kMeshioScript);
  std::string cmd = "/usr/bin/python3 " + script;
  for (const std::string& f : files) cmd += " '" + f + "'";
  const RunResult r = run_command(cmd + " 2>" + dir + "/meshio.err");
  INFO("meshio stderr: " << read_file(dir + "/meshio.err"));
  REQUIRE(r.exit_code == 0);
  REQUIRE(r.out.find("DONE") != std::string::npos);
  std::map<std::string, MeshioMesh> out;
  std::istringstream in(r.out);
  std::string line;
  MeshioMesh* m = nullptr;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string tag;
    ls >> tag;
    if (tag == "FILE") {
      std::string f;
      ls >> f;
      m = &out[f];
    } else if (tag == "P") {
      std::string x[3];
      ls >> x[0] >> x[1] >> x[2];
      // strtod is exact (correctly rounded) for repr's shortest round-trip text.
      for (const std::string& s : x) m->points.push_back(std::strtod(s.c_str(), nullptr));
    } else if (tag == "CELLS") {
      m->blocks.emplace_back();
      ls >> m->blocks.back().type;
    } else if (tag == "C") {
      long long v;
      while (ls >> v) m->blocks.back().cells.push_back(uint32_t(v));
    } else if (tag == "R") {
      long long v;
      while (ls >> v) m->blocks.back().refs.push_back(int(v));
    } else if (tag == "F") {
      std::string name;
      int t = 0, d = 0;
      ls >> name >> t >> d;
      m->names[name] = {t, d};
    } else if (tag == "D") {
      std::string name, x;
      ls >> name;
      while (ls >> x) m->blocks.back().data[name].push_back(std::strtod(x.c_str(), nullptr));
    }
  }
  return out;
}

}  // namespace vtm_test
