// SPDX-License-Identifier: GPL-3.0-or-later
// Graph assembly of the medial axis (no CGAL): contraction of degree-2 runs into chains.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

namespace mbtopo {

// Chains of the live pieces of a medial graph, between nodes of degree other than 2.
// All arrays are flat, row-major.
struct MedialChains {
  std::vector<std::int64_t> nodes;          // C * 2: start and end node of each chain
  std::vector<std::int64_t> piece_offsets;  // C + 1 into pieces / reversed
  std::vector<std::int64_t> pieces;         // the pieces of each chain, in walking order
  std::vector<std::int8_t> reversed;        // 1 where a piece is walked from its end node to its start
  std::vector<std::int64_t> degree;         // n_nodes: live piece ends at each node
};

// Walk the live pieces (alive[j] != 0; piece j joins nodes piece_nodes[2j] and [2j + 1], both
// < n_nodes) into chains. Chains start at the nodes of degree other than 2 in increasing node
// order, each node's pieces in increasing piece order; at a degree-2 node a chain continues
// with the node's first unused piece. The pieces left over form closed loops through degree-2
// nodes only: each becomes one chain, starting (and ending) at its smallest node.
// Throws ContractError on a node id out of range.
MedialChains contract_chains(const std::int64_t* piece_nodes, const std::uint8_t* alive, std::size_t n_pieces,
                             std::size_t n_nodes);

}  // namespace mbtopo
