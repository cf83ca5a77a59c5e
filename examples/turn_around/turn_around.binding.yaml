# turn_around on the simulated robot: TURN is the plug-in class, facing the plug-in predicate.
binding: turn_around
world: office
primitives:
  TURN: turn_plugin:TurnInPlace
variables:
  facing: {"turn_plugin:facing": {values: [out, back]}}
campaign: {horizon: 5}     # a nominal run takes ~4.4 s: campaign faults are drawn in [0, 5] s
