"""What the generated speech corpus says: rooms, phrasings, voices and talk that is not a command.

Everything comes in two disjoint halves. ``dev`` is what the speech pipeline may be tuned on;
``heldout`` (other rooms, other phrasings, other voices, other noise) is what it is judged by and
must never be looked at while tuning. Nothing here is taken from ../shared: those sets are
development data of their own.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Room:
    name: str
    labels: dict[str, tuple[str, ...]]  # label name -> aliases


DEV_ROOMS = [
    Room(
        "kitchen",
        {
            "fridge": ("refrigerator",),
            "stove": ("cooker",),
            "dishwasher": (),
            "kettle": (),
            "dining table": (),
            "pantry": (),
            "back door": (),
        },
    ),
    Room(
        "office",
        {
            "printer": (),
            "bookshelf": ("bookcase",),
            "filing cabinet": (),
            "water cooler": (),
            "desk lamp": (),
            "coat rack": (),
            "meeting table": (),
        },
    ),
    Room(
        "lab",
        {
            "workbench": (),
            "3D printer": ("three D printer",),
            "oscilloscope": ("scope",),
            "robot arm": (),
            "charging dock": ("charger",),
            "fume hood": (),
            "sink": (),
        },
    ),
    Room(
        "living room",
        {
            "sofa": ("couch",),
            "television": ("TV",),
            "fireplace": (),
            "coffee table": (),
            "floor lamp": (),
            "piano": (),
            "window": (),
        },
    ),
    Room(
        "ward",
        {
            "bed": (),
            "nurse station": ("nurses station",),
            "wheelchair": (),
            "medicine cabinet": (),
            "curtain": (),
            "door": (),
            "monitor": (),
        },
    ),
]

HELDOUT_ROOMS = [
    Room(
        "warehouse",
        {
            "loading dock": (),
            "forklift": (),
            "pallet rack": ("shelving",),
            "conveyor belt": ("conveyor",),
            "fire extinguisher": (),
            "office door": (),
            "packing station": (),
        },
    ),
    Room(
        "classroom",
        {
            "blackboard": ("chalkboard",),
            "teacher's desk": (),
            "projector screen": ("screen",),
            "radiator": (),
            "bookcase": (),
            "door": (),
            "globe": (),
        },
    ),
    Room(
        "garage",
        {
            "toolbox": (),
            "car": (),
            "drill press": (),
            "lathe": (),
            "garage door": (),
            "air compressor": ("compressor",),
            "tire rack": (),
        },
    ),
    Room(
        "cafe",
        {
            "counter": (),
            "espresso machine": ("coffee machine",),
            "cash register": ("till",),
            "menu board": (),
            "trash bin": ("bin",),
            "high chair": (),
            "entrance": (),
        },
    ),
    Room(
        "bedroom",
        {
            "bed": (),
            "wardrobe": ("closet",),
            "dresser": (),
            "nightstand": ("bedside table",),
            "bathroom door": (),
            "mirror": (),
            "recliner": (),
        },
    ),
]

# Places people name that a room may not have. A command naming one must create nothing for it.
ELSEWHERE = [
    "piano",
    "bathtub",
    "cupboard",
    "aquarium",
    "treadmill",
    "grandfather clock",
    "swimming pool",
    "bicycle",
    "painting",
    "sculpture",
    "fish tank",
    "vending machine",
    "elevator",
    "staircase",
    "fireplace",
    "ironing board",
    "washing machine",
    "photocopier",
    "bookshelf",
    "mirror",
]

# {a}, {b}, {c}: places in spoken order. {f}: a filler or hesitation, or nothing.
ADD_TEMPLATES = {
    "dev": {
        1: [
            "put one here facing the {a}",
            "{f} make a beacon here looking at the {a}",
            "here, toward the {a} please",
            "I want a goal here facing the {a}",
            "add a spot that faces the {a}",
            "face the {a}",
            "{f} place one here, um, facing the {a}",
            "make one looking at the {a}",
        ],
        2: [
            "one facing the {a} and one facing the {b}",
            "first the {a}, then the {b}",
            "make two, the {a} and the {b}",
            "put one toward the {a}, {f} another toward the {b}",
        ],
        3: [
            "one facing the {a}, one facing the {b} and one facing the {c}",
            "make three: the {a}, the {b} and the {c}",
            "one toward the {a}, then the {b}, then the {c}",
        ],
    },
    "heldout": {
        1: [
            "could you put a marker here facing the {a}",
            "set a point right here that looks toward the {a}",
            "okay, {f} this one should face the {a}",
            "create one pointing at the {a}",
            "mark here, oriented toward the {a}",
            "let's have one here facing the {a}",
            "{f} so, one here looking toward the {a}",
            "the {a}, this spot",
        ],
        2: [
            "a beacon here facing the {a} and a second one facing the {b}",
            "two goals, the first facing the {a}, the second facing the {b}",
            "{f} one looking at the {a}, and this one looking at the {b}",
            "this one faces the {a} and this one the {b}",
        ],
        3: [
            "this one faces the {a}, this one the {b}, and this last one the {c}",
            "one looking at the {a}, then one looking at the {b}, then one looking at the {c}",
            "three of them: {f} the {a}, the {b} and the {c}",
        ],
    },
}

EDIT_TEMPLATES = {
    "dev": ["move it here facing the {a}", "put it over here so it faces the {a}", "{f} over here, facing the {a}"],
    "heldout": [
        "shift this one here, facing the {a}",
        "bring it here and turn it toward the {a}",
        "now here, looking at the {a}",
    ],
}

# Short commands: the keyword must be heard, with or without a word around it.
KEYWORD_TEMPLATES = {
    "dev": {
        "take": ["take", "take this", "take this one"],
        "go": ["go", "go now", "okay go"],
        "delete": ["delete", "delete this", "delete that one"],
    },
    "heldout": {
        "take": ["take that", "okay, take this one", "take it"],
        "go": ["go there", "go please", "go ahead"],
        "delete": ["please delete this", "delete it", "okay, delete that"],
    },
}

# Words that sound like a keyword but are not it, said in that keyword's mode: none may act.
NEAR_MISSES = {
    "dev": {
        "take": ["fake", "make it", "tape", "okay, thanks"],
        "go": ["no", "oh no", "so", "hello"],
        "delete": ["the lead", "delight", "delay it", "a belief"],
    },
    "heldout": {
        "take": ["steak", "cake", "bake it", "wake up"],
        "go": ["no thanks", "I know", "low", "slow down"],
        "delete": ["deli", "relate", "the plate", "believe it"],
    },
}

FILLERS = {"dev": ["er,", "um,", "uh,", "okay,", ""], "heldout": ["hmm,", "well,", "so,", "right,", ""]}

# Talk that is not a command, said while a mode is active. Several lines hold words that sound
# like common place names (sink/think, door/more, desk/disk, chair/share, bed/bad, bin/been).
BACKGROUND = {
    "dev": [
        "did you see the game last night",
        "I think so too",
        "there is more coffee in the kitchen",
        "can you share the slides with me",
        "no, not yet",
        "hold on a second",
        "what time is the meeting",
        "the disk is almost full",
        "that was not bad at all",
        "I have been waiting for ages",
        "oh no",
        "hello, can you hear me",
        "we should order lunch soon",
        "sorry, I was talking to someone else",
    ],
    "heldout": [
        "did anyone see my keys",
        "I don't know what you mean",
        "let me think about it",
        "it's raining again outside",
        "could you close that for me later",
        "no, I'm fine, thanks",
        "so what do you think",
        "where did I put my phone",
        "the train was late this morning",
        "just a moment please",
        "hey, how are you doing",
        "I will call you back",
        "that's a really good idea",
        "wait, what did he say",
    ],
}


@dataclass(frozen=True)
class Voice:
    name: str  # espeak-ng voice (+variant); "mb-..." voices need the mbrola package and voice


VOICES = {
    "dev": [
        Voice("en-us+m3"),
        Voice("en-gb+f2"),
        Voice("en-gb-x-rp+m5"),
        Voice("en-us-nyc+f1"),
        Voice("en-029+m2"),
        Voice("mb-us1"),
        Voice("mb-de4-en"),
    ],
    "heldout": [
        Voice("en-gb-scotland+f4"),
        Voice("en-us+m7"),
        Voice("en-gb-x-gbclan+f5"),
        Voice("en-gb-x-gbcwmd+m4"),
        Voice("en-us+klatt3"),
        Voice("mb-us3"),
        Voice("mb-en1"),
        Voice("mb-fr1-en"),
    ],
}

# Noise that is mixed in, and how loud the speech is above it (dB); None is a clean recording.
NOISES = {
    "dev": ["pink", "white", "hum", None],
    "heldout": ["pink", "brown", "babble", None],
}
SNR_DB = {"dev": [25, 18, 12], "heldout": [22, 15, 10]}
REVERB_RT60_S = {"dev": [0.0, 0.3, 0.6], "heldout": [0.0, 0.4, 0.8]}
WPM = {"dev": [130, 150, 175, 200], "heldout": [140, 165, 185, 195]}

# --- only commands act: talk that names places, and commands in many shapes ------------------
# {a}, {b}: places of the room; {w}: one word of a place's name ("chess" of "chess board");
# {f}: a filler or nothing. Talk is said in add, edit and delete mode: none of it may make, move
# or delete a beacon.
TALK_TEMPLATES = {
    "dev": [
        "the {a} is broken again",
        "see you by the {a}",
        "who moved the {a}?",
        "let's play {w} later",
        "I left my bag next to the {a}",
        "can you clean the {a} later",
        "the {a} looks nice today",
        "did you fix the {a} yet",
        "he was looking at the {a} all morning",
        "there is coffee near the {a}",
        "meet me at the {a} in five minutes",
        "someone spilled water on the {a}",
        "we need a new {a}",
        "what happened to the {a}?",
        "the {a} needs cleaning",
        "I think the {a} is too far from the {b}",
    ],
    "heldout": [
        "why is the {a} so loud today",
        "I'll wait for you at the {a}",
        "have you seen the {a}",
        "she was standing by the {a} a minute ago",
        "my phone is on the {a}",
        "turn off the {a} when you leave",
        "the {a} has been acting up all week",
        "where is the {a}?",
        "I bought the {a} last year",
        "we moved the {a} yesterday",
        "is the {a} working now",
        "don't forget the {a}",
        "the {w} game is on tonight",
        "put the {a} back where it was",
        "he keeps staring at the {a}",
        "sorry, I was talking about the {a}",
    ],
}

# Commands as people say them: the paper's own words, other relations, fillers and hesitations,
# a bare name, several clauses. Each is an Add command (one or two places) or an Edit.
COMMAND_SHAPES = {
    "dev": [
        "make one here facing the {a}",
        "one here looking at the {a}",
        "put a goal here toward the {a}",
        "here, facing the {a} please",
        "so it faces the {a}",
        "{a}",
        "Make an object here facing {a}",
        "{f} could you put one, {f} right here facing the {a}",
        "one facing the {a}, then one facing the {b}",
        "{f} make a beacon here, {f} looking at the {a}",
    ],
    "heldout": [
        "okay, {f} a beacon right here, facing the {a}",
        "I'd like a goal here pointed at the {a}",
        "{f} the {a} please",
        "we need one here turned toward the {a}",
        "{f} let's put a marker here, {f} looking at the {a}",
        "give me one here that faces the {a}",
        "one here toward the {a}, and another toward the {b}",
        "{f} this one, {f} facing the {a}",
    ],
}

# Voices of other engines (flite, festival), for the held-out half only: a split tuned on espeak
# voices is judged on voices it never heard. "flite:NAME" and "festival:VOICE".
OTHER_ENGINE_VOICES = {
    "dev": ["flite:kal16"],
    "heldout": [
        "flite:slt",
        "flite:awb",
        "flite:rms",
        "festival:voice_kal_diphone",
        "festival:voice_cmu_us_slt_arctic_hts",
    ],
}
