//! fmi3GetFMUState, fmi3SetFMUState and their serialization: the frame of the FMI 2.0
//! layer ([`serialize`]: magic, format version, GUID, length, checksum) around a payload
//! marked as FMI 3.0's, holding the instance state and the model's own encoding.

use super::{Snapshot, PAYLOAD_MARK};
use crate::fmi3::state_machine::State;
use crate::fmi3::Fmi3Model;
use crate::fmu::serialize::{self, Put, Reader};
use crate::fmu::Interface;

impl<M: Fmi3Model> Snapshot<M> {
    /// fmi3SerializeFMUState: the framed bytes.
    pub fn serialize(&self) -> Vec<u8> {
        let mut payload = Vec::new();
        payload.put_u32(PAYLOAD_MARK);
        payload.put_u32(u32::from(self.state.bit()));
        let mut model = Vec::new();
        self.model.encode(&mut model);
        payload.put_bytes(&model);
        serialize::frame(M::GUID, &payload)
    }

    /// fmi3DeserializeFMUState: bytes that [`serialize`](Self::serialize) wrote, checked
    /// field by field and for consistency of the instance state with the model's phase.
    pub fn deserialize(bytes: &[u8]) -> Result<Self, String> {
        let payload = serialize::unframe(bytes, M::GUID)?;
        let mut r = Reader::new(payload);
        if r.u32()? != PAYLOAD_MARK {
            return Err("serialized state is not an FMI 3.0 state of this FMU (an FMI 2.0 one?)".into());
        }
        let bit = r.u32()?;
        let state = u16::try_from(bit)
            .ok()
            .and_then(State::from_bit)
            .ok_or_else(|| format!("serialized state has no valid instance state ({bit})"))?;
        let model = M::decode(r.bytes()?)?;
        r.finish()?;
        let consistent = matches!(
            (state, model.interface()),
            (State::Instantiated | State::InitializationMode, None)
                | (State::StepMode | State::StepDiscarded, Some(Interface::CoSimulation))
                | (State::EventMode | State::ContinuousTimeMode, Some(Interface::ModelExchange))
                | (State::Terminated, Some(_))
                | (State::Error, _)
        );
        if !consistent {
            let phase =
                model.interface().map_or("not initialized".to_string(), |i| format!("initialized for {}", i.name()));
            return Err(format!("serialized state is inconsistent: instance state {state} with a model {phase}"));
        }
        Ok(Snapshot { state, model })
    }
}
