//! (filled by the house move; see the room doc.)
