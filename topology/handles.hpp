#pragma once
// Strong handle types for the half-edge mesh (after pmp-library and CGAL's Surface_mesh):
// a vertex handle never compares with a face handle, and converts to an integer only through
// idx(), so an index of the wrong kind is a compile error instead of a silent bug.
#include <cstdint>
#include <functional>
#include <limits>

namespace malha {

template <class Tag>
class Handle {
 public:
  using index_type = std::uint32_t;
  static constexpr index_type invalid_index = std::numeric_limits<index_type>::max();

  constexpr Handle() = default;
  constexpr explicit Handle(index_type i) : idx_(i) {}

  /// The index into the mesh's flat arrays.
  constexpr index_type idx() const { return idx_; }
  constexpr bool valid() const { return idx_ != invalid_index; }

  constexpr bool operator==(Handle o) const { return idx_ == o.idx_; }
  constexpr bool operator!=(Handle o) const { return idx_ != o.idx_; }
  constexpr bool operator<(Handle o) const { return idx_ < o.idx_; }

 private:
  index_type idx_ = invalid_index;
};

using Vertex = Handle<struct VertexTag>;
using Halfedge = Handle<struct HalfedgeTag>;
using Edge = Handle<struct EdgeTag>;
using Face = Handle<struct FaceTag>;

}  // namespace malha

template <class Tag>
struct std::hash<malha::Handle<Tag>> {
  std::size_t operator()(malha::Handle<Tag> h) const noexcept { return h.idx(); }
};
