# expect: anchors | coplanar
# anchors along one wall edge cannot locate anything
type: lps_anchor_layout
version: '1'
mode: tdoa3
anchors:
  0: [0.0, 0.0, 0.15]
  1: [1.0, 0.0, 0.15]
  2: [2.0, 0.0, 0.15]
  3: [3.0, 0.0, 0.15]
  4: [4.0, 0.0, 0.15]
  5: [5.0, 0.0, 0.15]
