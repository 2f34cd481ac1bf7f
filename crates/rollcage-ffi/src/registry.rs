//! The table behind [`crate::RcWorld`] handles: a handle is a slot index and a
//! generation, so a destroyed or invented handle is refused instead of dereferenced.

use std::sync::Mutex;

use crate::{Error, RcStatus, RcWorld, Result, World};

/// Low 16 bits: slot index + 1 (so 0 is never a handle); high 16 bits: generation.
const INDEX_BITS: u32 = 16;
const MAX_WORLDS: usize = (1 << INDEX_BITS) - 1;

/// A slot's generations run 1 ..= `LAST_GENERATION`; destroying the world of its last
/// generation retires the slot for good, because the next generation would wrap to one
/// an old handle still carries and bring that handle back to life.
const LAST_GENERATION: u16 = u16::MAX;

struct Slot {
    generation: u16,
    world: Option<Box<World>>,
    /// Never used again (see [`LAST_GENERATION`]).
    retired: bool,
}

static SLOTS: Mutex<Vec<Slot>> = Mutex::new(Vec::new());

fn lock() -> std::sync::MutexGuard<'static, Vec<Slot>> {
    // A panic caught at the boundary may have poisoned the lock; the table itself is
    // still consistent (every change to it is a single assignment).
    SLOTS.lock().unwrap_or_else(|e| e.into_inner())
}

fn handle(index: usize, generation: u16) -> RcWorld {
    ((generation as u32) << INDEX_BITS) | (index as u32 + 1)
}

fn invalid(h: RcWorld) -> Error {
    Error::new(
        RcStatus::InvalidHandle,
        format!("world handle {h:#x} is not a live world (never created, or destroyed)"),
    )
}

/// Stores `world` and returns its handle.
pub(crate) fn insert(world: World) -> Result<RcWorld> {
    let mut slots = lock();
    if let Some((i, slot)) = slots
        .iter_mut()
        .enumerate()
        .find(|(_, s)| s.world.is_none() && !s.retired)
    {
        slot.world = Some(Box::new(world));
        return Ok(handle(i, slot.generation));
    }
    if slots.len() >= MAX_WORLDS {
        let retired = slots.iter().filter(|s| s.retired).count();
        return Err(Error::new(
            RcStatus::TooManyWorlds,
            format!(
                "{} worlds are alive and {retired} slots are retired (each after {LAST_GENERATION} worlds): destroy some first",
                MAX_WORLDS - retired
            ),
        ));
    }
    slots.push(Slot {
        generation: 1,
        world: Some(Box::new(world)),
        retired: false,
    });
    Ok(handle(slots.len() - 1, 1))
}

fn find(slots: &mut [Slot], h: RcWorld) -> Result<&mut Slot> {
    let index = (h & ((1 << INDEX_BITS) - 1)) as usize;
    let generation = (h >> INDEX_BITS) as u16;
    if index == 0 {
        return Err(invalid(h));
    }
    match slots.get_mut(index - 1) {
        Some(s) if s.generation == generation && s.world.is_some() => Ok(s),
        _ => Err(invalid(h)),
    }
}

/// Destroys the world behind `h`.
pub(crate) fn remove(h: RcWorld) -> Result<()> {
    let world = {
        let mut slots = lock();
        let slot = find(&mut slots, h)?;
        // Generations start at 1 and never wrap: a handle of a destroyed world must stay
        // invalid for the life of the process, so a slot that has used its last
        // generation is retired instead of reused.
        if slot.generation == LAST_GENERATION {
            slot.retired = true;
        } else {
            slot.generation += 1;
        }
        slot.world.take()
    };
    drop(world);
    Ok(())
}

/// Runs `f` on the world behind `h`.
pub(crate) fn with<T>(h: RcWorld, f: impl FnOnce(&mut World) -> Result<T>) -> Result<T> {
    let mut slots = lock();
    let slot = find(&mut slots, h)?;
    match slot.world.as_deref_mut() {
        Some(w) => f(w),
        None => Err(invalid(h)),
    }
}
