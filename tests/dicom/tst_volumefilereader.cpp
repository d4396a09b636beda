#include "VolumeFileReader.h"

#include <itkImage.h>
#include <itkImageFileWriter.h>

#include <QTemporaryDir>
#include <QTest>

using namespace fovea;

namespace {

template <typename T>
typename itk::Image<T, 3>::Pointer makeImage(const std::function<T(int, int, int)>& value) {
    using Image = itk::Image<T, 3>;
    auto image = Image::New();
    typename Image::RegionType region;
    region.SetSize({{5, 4, 3}});
    image->SetRegions(region);
    const double spacing[3] = {0.5, 0.75, 2.0};
    const double origin[3] = {-10, 20, 5};
    image->SetSpacing(spacing);
    image->SetOrigin(origin);
    typename Image::DirectionType direction;
    direction.Fill(0);
    direction(1, 0) = 1; // i along +y
    direction(0, 1) = -1; // j along -x
    direction(2, 2) = 1;
    image->SetDirection(direction);
    image->Allocate();
    for (int k = 0; k < 3; ++k)
        for (int j = 0; j < 4; ++j)
            for (int i = 0; i < 5; ++i)
                image->SetPixel({{i, j, k}}, value(i, j, k));
    return image;
}

template <typename Image> void write(const Image& image, const std::string& path) {
    auto writer = itk::ImageFileWriter<typename Image::ObjectType>::New();
    writer->SetFileName(path);
    writer->SetInput(image);
    writer->Update();
}

} // namespace

class TestVolumeFileReader : public QObject {
    Q_OBJECT
    QTemporaryDir m_dir;

    std::string path(const char* name) const { return m_dir.filePath(name).toStdString(); }

  private slots:
    void shortMetaImageReadsExactlyWithGeometry() {
        write(makeImage<short>([](int i, int j, int k) { return short(i - 100 * j + 1000 * k); }), path("ct.mha"));
        const VolumeFile f = readVolumeFile(path("ct.mha"));
        const Volume& v = f.volume;
        QCOMPARE(v.dims(), (Dims{5, 4, 3}));
        QCOMPARE(v.at(4, 3, 2), int16_t(4 - 300 + 2000));
        QCOMPARE(v.valueMap, (ValueMap{1, 0}));
        QCOMPARE(v.spacing, (Vec3{0.5, 0.75, 2.0}));
        QCOMPARE(v.origin, (Vec3{-10, 20, 5}));
        QCOMPARE(v.direction.column(0), (Vec3{0, 1, 0}));
        QCOMPARE(v.direction.column(1), (Vec3{-1, 0, 0}));
        QVERIFY(f.warnings.empty());
    }

    void wideUnsignedKeepsItsRangeExactly() {
        // MR-like uint16 above 32767: shifted into int16, nothing clipped.
        write(makeImage<unsigned short>([](int i, int j, int k) { return static_cast<unsigned short>(60000 + i + j + k); }),
              path("mr.nrrd"));
        const Volume v = readVolumeFile(path("mr.nrrd")).volume;
        QCOMPARE(v.valueMap.toValue(v.at(4, 3, 2)), 60009.0);
        QCOMPARE(v.valueMap.toValue(v.at(0, 0, 0)), 60000.0);
    }

    void fractionalFloatIsQuantisedWithAWarning() {
        write(makeImage<float>([](int i, int, int) { return float(i) * 0.1f; }), path("f.nii.gz"));
        const VolumeFile f = readVolumeFile(path("f.nii.gz"));
        QCOMPARE(f.warnings.size(), size_t(1));
        QVERIFY(std::abs(f.volume.valueMap.toValue(f.volume.at(4, 0, 0)) - 0.4) < 1e-5);
        QVERIFY(std::abs(f.volume.valueMap.toValue(f.volume.at(0, 0, 0))) < 1e-5);
    }

    void badFilesGiveOneLineErrors() {
        QVERIFY_THROWS_EXCEPTION(InputError, readVolumeFile(path("missing.mha")));
        QFile junk(m_dir.filePath("junk.nrrd"));
        QVERIFY(junk.open(QIODevice::WriteOnly));
        junk.write("this is not an image\n");
        junk.close();
        QVERIFY_THROWS_EXCEPTION(InputError, readVolumeFile(path("junk.nrrd")));
        QVERIFY(isVolumeFileName("a/B.NII.GZ"));
        QVERIFY(!isVolumeFileName("a/b.dcm"));
    }
};

QTEST_GUILESS_MAIN(TestVolumeFileReader)
#include "tst_volumefilereader.moc"
