// config/sim.yaml through the plugin registry: one 7.4-style run on the in-process sim devices,
// checked against the simulator's truth.

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>

#include "gyrocal/api/plugin_registry.hpp"
#include "gyrocal/api/station_devices.hpp"
#include "gyrocal/sim/sim_station.hpp"
#include "gyrocal/station/station.hpp"

namespace gyrocal::drivers {
namespace {

using namespace std::chrono_literals;

class SimStationDevices : public ::testing::Test {
  protected:
    void SetUp() override {
        for (const auto& e : registry_.load_directory(GYROCAL_PLUGIN_BUILD_DIR)) {
            ADD_FAILURE() << e.describe();
        }
        devices_ = station::make_devices(
            station::load_station(std::string{GYROCAL_SOURCE_DIR} + "/config/sim.yaml", &registry_),
            registry_, clock_);
        for (Device* d :
             std::initializer_list<Device*>{devices_.turntable.get(), devices_.gyro.get(),
                                            devices_.trigger.get(), devices_.environment.get()}) {
            ASSERT_NE(d, nullptr);
            ASSERT_TRUE(d->connect().ok());
            ASSERT_TRUE(d->activate().ok());
        }
    }
    sim::SimStation& truth() {
        return *std::static_pointer_cast<sim::SimStation>(devices_.host->shared.at("sim.station"));
    }
    void wait_in_position() {
        for (int i = 0; i < 1000; ++i) {
            const auto s = devices_.turntable->status();
            ASSERT_TRUE(s.ok());
            if (s.value().in_position && !s.value().moving) {
                return;
            }
            clock_.sleep_for(100ms);
        }
        FAIL() << "the table never arrived";
    }

    PluginRegistry registry_;  // outlives the devices
    VirtualClock clock_;
    StationDevices devices_;
};

TEST_F(SimStationDevices, OneRunOfClause74) {
    Turntable& table = *devices_.turntable;
    GyroDaq& gyro = *devices_.gyro;
    // Zero both at 0°, then 0 → 90° at 60 °/s: 0.5 + 1 + 0.5 = 2 s with 120 °/s².
    ASSERT_TRUE(table.zero().ok());
    ASSERT_TRUE(gyro.zero().ok());
    ASSERT_TRUE(table.move_to(Angle::degrees(90.0), AngularRate::deg_per_s(60.0)).ok());
    wait_in_position();
    const auto event = devices_.trigger->fire();
    ASSERT_TRUE(event.ok());
    const auto sample = gyro.read_latched(event.value().id, Seconds{1.0});
    ASSERT_TRUE(sample.ok()) << sample.error().describe();
    PositionLatch* latch = table.position_latch();
    ASSERT_NE(latch, nullptr);
    if (latch == nullptr) {
        return;  // (for the compiler's null-dereference analysis; ASSERT_NE already failed)
    }
    const auto standard = latch->latched_position(event.value().id);
    ASSERT_TRUE(standard.ok());

    // The encoder reads the target at rest: Sᵢ = 90° exactly.
    EXPECT_DOUBLE_EQ(standard.value().angle.deg(), 90.0);
    // Counts since the zero are whole counts of the inertial angle sensed since the zero:
    // within one count of K_true·θs (truth), whatever the errors.
    const sim::Truth t = truth().truth();
    EXPECT_NEAR(static_cast<double>(sample.value().counts), t.k_true * t.sensed_deg, 1.0);
    // Eᵢ = Mᵢ − Sᵢ stays within the injected errors at 90° (config/sim.yaml): scale 0.4 ppm·90°
    // = 0.13″, non-linearity 0.5″·(1 − cos 90°)/2 = 0.25″, positioning ≤ 0.08″, rate error
    // ≈ 0.03″, tilt-coupled Earth rate 0.02 °/h over ~2 s ≈ 0.01″, bias and ARW ≈ 0.05″:
    // under 0.6″ together; 1″ leaves margin for the noise.
    const double e_arcsec = (sample.value().angle.deg() - 90.0) * 3600.0;
    EXPECT_LT(std::abs(e_arcsec), 1.0) << e_arcsec;
    EXPECT_EQ(sample.value().trigger, event.value().id);
}

TEST_F(SimStationDevices, MotorisedPointingAndEnvironment) {
    AxisPointer* pointer = devices_.turntable->axis_pointer();
    ASSERT_NE(pointer, nullptr);
    if (pointer == nullptr) {
        return;
    }
    ASSERT_TRUE(pointer->set_pointing(Pointing::north).ok());
    clock_.sleep_for(21s);  // pointing_time_s 20 in config/sim.yaml
    EXPECT_EQ(devices_.turntable->pointing().value(), Pointing::north);
    const auto env = devices_.environment->read();
    ASSERT_TRUE(env.ok());
    // 20 °C with a 0.05 °C/h drift and a ±0.1 °C swing: within 20 ± 0.2 °C in the first minute.
    EXPECT_NEAR(env.value().temperature_c, 20.0, 0.2);
    EXPECT_NEAR(env.value().humidity_pct, 45.0, 0.1);
}

TEST_F(SimStationDevices, StreamedSamplesArriveInOrderWithoutLoss) {
    ASSERT_TRUE(devices_.gyro->start_stream(200.0).ok());
    clock_.sleep_for(1s);
    const auto samples = devices_.gyro->take_samples();
    ASSERT_TRUE(samples.ok());
    ASSERT_EQ(samples.value().size(), 200U);  // 200 Hz for 1 s
    for (const auto& s : samples.value()) {
        EXPECT_EQ(s.lost_before, 0U);
    }
}

TEST_F(SimStationDevices, MotionNeedsAnActiveDevice) {
    devices_.turntable->deactivate();
    const auto r = devices_.turntable->move_to(Angle::degrees(10), AngularRate::deg_per_s(10));
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, Errc::invalid_state);
    EXPECT_NE(r.error().message.find("needs an active device (it is connected)"),
              std::string::npos);
}

}  // namespace
}  // namespace gyrocal::drivers

namespace gyrocal::drivers {
namespace {

TEST(LabExampleStation, EveryDeviceIsMadeFromTheExampleConfig) {
    // config/lab-example.yaml names real hardware (Modbus TCP, SocketCAN, Modbus RTU): the
    // station checker makes the devices, which validates every parameter without connecting
    // to anything; then they are made again for use.
    PluginRegistry registry;
    for (const auto& e : registry.load_directory(GYROCAL_PLUGIN_BUILD_DIR)) {
        ADD_FAILURE() << e.describe();
    }
    VirtualClock clock;
    StationDevices d;
    try {
        const station::Station s = station::load_station(
            std::string{GYROCAL_SOURCE_DIR} + "/config/lab-example.yaml", &registry);
        EXPECT_FALSE(s.simulated);
        d = station::make_devices(s, registry, clock);
    } catch (const InputError& e) {
        FAIL() << e.what();
    }
    ASSERT_NE(d.turntable, nullptr);
    ASSERT_NE(d.gyro, nullptr);
    ASSERT_NE(d.trigger, nullptr);
    ASSERT_NE(d.environment, nullptr);
    EXPECT_EQ(d.turntable->state(), DeviceState::unconfigured);
}

}  // namespace
}  // namespace gyrocal::drivers
