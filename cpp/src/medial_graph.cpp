// SPDX-License-Identifier: GPL-3.0-or-later
// Contraction of the medial axis into chains (no CGAL; see mbtopo/medial_graph.hpp).
#include "mbtopo/medial_graph.hpp"

#include <string>

#include "mbtopo/errors.hpp"

namespace mbtopo {

MedialChains contract_chains(const std::int64_t* piece_nodes, const std::uint8_t* alive, std::size_t n_pieces,
                             std::size_t n_nodes) {
  MedialChains out;
  out.degree.assign(n_nodes, 0);
  for (std::size_t j = 0; j < n_pieces; ++j) {
    if (!alive[j]) continue;
    for (int e = 0; e < 2; ++e) {
      const std::int64_t u = piece_nodes[2 * j + e];
      if (u < 0 || static_cast<std::size_t>(u) >= n_nodes)
        throw ContractError("contract_chains: piece " + std::to_string(j) + " has node " + std::to_string(u) +
                            " out of range 0.." + std::to_string(n_nodes - 1));
      ++out.degree[u];
    }
  }
  // Incidences (piece, end) of every node, in increasing piece order (CSR).
  std::vector<std::int64_t> first(n_nodes + 1, 0);
  for (std::size_t u = 0; u < n_nodes; ++u) first[u + 1] = first[u] + out.degree[u];
  std::vector<std::int64_t> fill(first.begin(), first.end() - 1);
  std::vector<std::int64_t> inc_piece(first[n_nodes]);
  std::vector<std::int8_t> inc_end(first[n_nodes]);
  for (std::size_t j = 0; j < n_pieces; ++j) {
    if (!alive[j]) continue;
    for (int e = 0; e < 2; ++e) {
      const std::int64_t u = piece_nodes[2 * j + e];
      inc_piece[fill[u]] = static_cast<std::int64_t>(j);
      inc_end[fill[u]++] = static_cast<std::int8_t>(e);
    }
  }
  std::vector<char> used(n_pieces, 0);
  out.piece_offsets.push_back(0);
  auto walk = [&](std::int64_t start, std::int64_t j, int end) {
    std::int64_t v = start;
    for (;;) {
      used[j] = 1;
      out.pieces.push_back(j);
      out.reversed.push_back(static_cast<std::int8_t>(end == 1));
      v = piece_nodes[2 * j + 1 - end];
      if (out.degree[v] != 2 || v == start) break;
      std::int64_t k = -1;
      int ke = 0;
      for (std::int64_t i = first[v]; i < first[v + 1]; ++i)
        if (!used[inc_piece[i]]) {
          k = inc_piece[i];
          ke = inc_end[i];
          break;
        }
      if (k < 0) break;
      j = k;
      end = ke;
    }
    out.nodes.push_back(start);
    out.nodes.push_back(v);
    out.piece_offsets.push_back(static_cast<std::int64_t>(out.pieces.size()));
  };
  for (int pass = 0; pass < 2; ++pass) {  // pass 1: closed loops made only of degree-2 nodes
    for (std::size_t u = 0; u < n_nodes; ++u) {
      if (pass == 0 && out.degree[u] == 2) continue;
      for (std::int64_t i = first[u]; i < first[u + 1]; ++i)
        if (!used[inc_piece[i]]) walk(static_cast<std::int64_t>(u), inc_piece[i], inc_end[i]);
    }
  }
  return out;
}

}  // namespace mbtopo
