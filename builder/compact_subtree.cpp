#include "builder/compact_subtree.h"

#include <bit>
#include <stdexcept>

namespace kdt::builder {
namespace {

constexpr uint32_t kMax30 = (1u << 30) - 1;

uint32_t word(uint32_t low, size_t high) {
  if (high > kMax30) throw std::length_error("kdbuild: a subtree too large to compact");
  return low | uint32_t(high) << 2;
}

void count(const TmpNode& n, size_t& nodes, size_t& refs) {
  ++nodes;
  if (n.is_leaf()) {
    refs += n.ref_count;
    return;
  }
  count(n.children[0], nodes, refs);
  count(n.children[1], nodes, refs);
}

void emit(TmpNode& n, CompactSubtree& c) {
  const size_t index = c.nodes.size();
  c.nodes.push_back({});
  if (n.is_leaf()) {
    c.nodes[index] = {word(3, n.ref_count), uint32_t(c.refs.size())};
    c.refs.insert(c.refs.end(), n.refs.get(), n.refs.get() + n.ref_count);
    n.refs.reset();
    return;
  }
  emit(n.children[0], c);
  const size_t above = c.nodes.size();
  emit(n.children[1], c);
  c.nodes[index] = {word(uint32_t(n.axis), above), std::bit_cast<uint32_t>(n.split)};
  n.children.reset();
}

}  // namespace

void compact_subtree(TmpNode& subtree, TmpNode& out) {
  size_t nodes = 0, refs = 0;
  count(subtree, nodes, refs);
  if (refs > UINT32_MAX) throw std::length_error("kdbuild: a subtree too large to compact");
  auto c = std::make_unique<CompactSubtree>();
  c->nodes.reserve(nodes);  // exactly: no slack held until the layout
  c->refs.reserve(refs);
  emit(subtree, *c);
  out = TmpNode{};
  out.axis = 4;
  out.compact = std::move(c);
}

}  // namespace kdt::builder
