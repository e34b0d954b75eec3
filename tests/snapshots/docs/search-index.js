window.APO_INDEX = [
 {
  "href": "entries/sensor/lrf.html",
  "id": "lrf",
  "kind": "sensor",
  "title": "Slit-laser range finder on a four-DOF manipulator (the paper's Fig. 9)"
 },
 {
  "href": "entries/sensing-primitive/circular_edge.html",
  "id": "circular_edge",
  "kind": "sensing-primitive",
  "title": "Circular edge"
 },
 {
  "href": "entries/sensing-primitive/cylindrical_face.html",
  "id": "cylindrical_face",
  "kind": "sensing-primitive",
  "title": "Cylindrical face"
 },
 {
  "href": "entries/sensing-primitive/planar_face.html",
  "id": "planar_face",
  "kind": "sensing-primitive",
  "title": "Planar face"
 },
 {
  "href": "entries/sensing-primitive/straight_edge.html",
  "id": "straight_edge",
  "kind": "sensing-primitive",
  "title": "Straight edge"
 },
 {
  "href": "entries/contact-configuration/peg_free.html",
  "id": "peg_free",
  "kind": "contact-configuration",
  "title": "A round peg of radius 5 mm above its hole, no contact (Fig. 5d, Fig. 8 initial)"
 },
 {
  "href": "entries/contact-configuration/peg_in_round_hole.html",
  "id": "peg_in_round_hole",
  "kind": "contact-configuration",
  "title": "A round peg of radius 5 mm in a round hole, touching all round over 15 mm (Fig. 5d final)"
 }
];
