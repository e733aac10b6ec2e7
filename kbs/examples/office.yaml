image: office.png
style: blueprint
scale: {m_per_px: 0.05}
rooms:
- name: lobby
  label_px: [99.2, 83.5]
  aliases: []
- name: '101'
  label_px: [242.15, 83.5]
  aliases: [room 101]
- name: '102'
  label_px: [377.933, 83.5]
  aliases: [room 102]
- name: '103'
  label_px: [513.682, 83.5]
  aliases: [room 103]
- name: '104'
  label_px: [652.698, 83.5]
  aliases: [room 104]
- name: kitchen
  label_px: [104.65, 231.5]
  aliases: []
- name: '105'
  label_px: [243.083, 231.5]
  aliases: [room 105]
- name: '106'
  label_px: [380.433, 231.5]
  aliases: [room 106]
- name: '107'
  label_px: [552.707, 231.5]
  aliases: [room 107]
- name: '108'
  label_px: [662.707, 231.5]
  aliases: [room 108]
- name: '109'
  label_px: [400.0, 334.423]
  aliases: [room 109]
- name: '110'
  label_px: [400.0, 430.423]
  aliases: [room 110]
- name: '111'
  label_px: [546.843, 357.5]
  aliases: [room 111]
- name: '112'
  label_px: [656.843, 357.5]
  aliases: [room 112]
- name: meeting room
  label_px: [521.267, 527.5]
  aliases: [meeting]
- name: '113'
  label_px: [653.267, 527.5]
  aliases: [room 113]
doors:
- centre_px: [91.502, 135.5]
  width_m: 0.9
  name: D1
  tags: []
- centre_px: [231.481, 135.5]
  width_m: 0.9
  name: D2
  tags: []
- centre_px: [337.271, 135.5]
  width_m: 0.9
  name: D3
  tags: []
- centre_px: [518.161, 135.5]
  width_m: 0.9
  name: D4
  tags: []
- centre_px: [679.408, 135.5]
  width_m: 0.9
  name: D5
  tags: []
- centre_px: [71.645, 179.5]
  width_m: 0.9
  name: D6
  tags: []
- centre_px: [267.51, 179.5]
  width_m: 0.9
  name: D7
  tags: []
- centre_px: [378.817, 179.5]
  width_m: 0.9
  name: D8
  tags: []
- centre_px: [555.981, 179.5]
  width_m: 0.9
  name: D9
  tags: []
- centre_px: [638.076, 179.5]
  width_m: 0.9
  name: D10
  tags: []
- centre_px: [452.0, 342.801]
  width_m: 0.9
  name: D11
  tags: []
- centre_px: [452.0, 436.768]
  width_m: 0.9
  name: D12
  tags: []
- centre_px: [544.091, 431.5]
  width_m: 0.9
  name: D13
  tags: []
- centre_px: [668.759, 431.5]
  width_m: 0.9
  name: D14
  tags: []
- centre_px: [556.797, 475.5]
  width_m: 0.9
  name: D15
  tags: []
- centre_px: [654.263, 475.5]
  width_m: 0.9
  name: D16
  tags: []
entrances:
- name: entrance
  px: [34.0, 157.5]
robot_radius_m: 0.25
