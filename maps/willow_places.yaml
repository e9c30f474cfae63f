# Named places of the Willow Garage office building (data/realmaps/willow.yaml), map frame, metres.
# Picked by hand at room centres of the SLAM map; the names are plausible uses of the rooms, not the building's own.
# maps/willow.yaml is made from these: see docs/grid_topomap.md.
places:
  - {name: Lobby, x: 15.2, y: 25.4}
  - {name: Kitchen, x: 9.4, y: 11.9}
  - {name: Lab_East, x: 43.3, y: 29.0}
  - {name: Lab_South, x: 42.5, y: 13.4}
  - {name: Conference, x: 27.2, y: 34.7}
  - {name: Server_Room, x: 24.5, y: 38.3}
  - {name: Mail_Room, x: 23.2, y: 24.0}
  - {name: Office_NW, x: 11.0, y: 42.9}
  - {name: Office_N, x: 32.0, y: 44.0}
  - {name: Office_NE, x: 47.7, y: 42.8}
  - {name: Office_E, x: 53.6, y: 21.8}
  - {name: Office_SW, x: 4.9, y: 3.4}
  - {name: Office_S, x: 24.3, y: 4.0}
  - {name: Office_SE, x: 47.6, y: 3.9}
