//! What the valve and the brake models share of hydraulics, so that the oil on both sides
//! of the brake port is one law and a contact is rounded the same way in both:
//! - [`oil`]: the oil's compressibility, entrained air down to the vapour pressure;
//! - [`smooth`]: C¹ regularisations of orifices, end stops, contacts and saturations.

pub mod oil;
pub mod smooth;
