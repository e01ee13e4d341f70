# Grasp-type rules of GraspDreamer Bench's offline reasoner (retarget/affordance.h).
#
# Which of the 12 Feix types (Wake et al.'s subset) a human would use for a task
# on an object part. Rules are tried in order; the first whose task, object
# and part patterns all match decides. A pattern is "*" (anything) or names
# separated by "|"; object patterns match the object's category (mug, knife,
# ...). The last rule must match everything.
#
# Types: LargeDiameter, MediumWrap, AdductedThumb, Prismatic4Finger,
# Prismatic3Finger, Prismatic2Finger, PowerDisk, PowerSphere,
# PrecisionSphere, Tripod, ExtensionType, Sphere4Finger.
#
# Why these: power wraps where the task loads the hand (pouring, hammering,
# cutting, drinking from a body held in the fist); pad oppositions where the
# part is thin or the task hands the object over and leaves the other part
# free; a tripod for small compact parts such as caps.
schema: 1
rules:
  - {task: "*", object: "*", part: "cap|lid", type: Tripod, why: "small compact part turned by the finger pads"}
  - {task: "*", object: "*", part: "blade", type: Prismatic2Finger, why: "a thin plate is pinched, never wrapped"}
  - {task: "handover|hand_over|give", object: "*", part: "*", type: Prismatic2Finger, why: "a handover pinches, leaving the rest of the object to the receiver"}
  - {task: "*", object: "mug|cup", part: "handle", type: Prismatic3Finger, why: "a mug's D handle takes the index and middle through it against the thumb"}
  - {task: "*", object: "knife|screwdriver|spatula|hammer|pan|brush|spoon", part: "handle", type: MediumWrap, why: "a tool's handle is wrapped by the fist to transmit force"}
  - {task: "*", object: "bottle|mug|cup|can|jar", part: "body", type: LargeDiameter, why: "a wide cylinder is held in the palm with all fingers around it"}
  - {task: "*", object: "*", part: "head", type: PowerSphere, why: "a bulky end is held with the palm over it"}
  - {task: "*", object: "*", part: "*", type: MediumWrap, why: "the default power grasp"}
